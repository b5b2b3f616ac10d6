// Tests of tiltctl/core/status.hpp: every Status has its own, non-null name.

#include <cstdint>
#include <cstring>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>

#include "tiltctl/core/status.hpp"

using tiltctl::Status;
using tiltctl::to_string;

namespace {

// The full list, written out independently of the header's switch.
const std::vector<std::pair<Status, std::string>>& all_statuses() {
  static const std::vector<std::pair<Status, std::string>> list = {
      {Status::Ok, "Ok"},
      {Status::InvalidArgument, "InvalidArgument"},
      {Status::NotStabilizable, "NotStabilizable"},
      {Status::NotDetectable, "NotDetectable"},
      {Status::Singular, "Singular"},
      {Status::NotConverged, "NotConverged"},
      {Status::Infeasible, "Infeasible"},
      {Status::MaxIterations, "MaxIterations"},
      {Status::Cycling, "Cycling"},
      {Status::NonConvex, "NonConvex"},
  };
  return list;
}

}  // namespace

TEST_CASE("to_string names every Status by its enumerator", "[core][status]") {
  for (const auto& entry : all_statuses()) {
    const char* name = to_string(entry.first);
    REQUIRE(name != nullptr);
    CHECK(std::string(name) == entry.second);
  }
}

TEST_CASE("Status names are distinct and never \"Unknown\"", "[core][status]") {
  std::set<std::string> names;
  for (const auto& entry : all_statuses()) {
    const char* name = to_string(entry.first);
    REQUIRE(name != nullptr);
    CHECK(std::strlen(name) > 0);
    CHECK(std::string(name) != "Unknown");
    names.insert(name);
  }
  CHECK(names.size() == all_statuses().size());
}

TEST_CASE("Status enumerators are distinct values, Ok first", "[core][status]") {
  std::set<int> values;
  for (const auto& entry : all_statuses()) values.insert(static_cast<int>(entry.first));
  CHECK(values.size() == all_statuses().size());
  CHECK(static_cast<int>(Status::Ok) == 0);  // a zero-initialised Status means success
  STATIC_REQUIRE(sizeof(Status) == 1);
}

TEST_CASE("to_string of a value outside the enum is non-null \"Unknown\"", "[core][status]") {
  // Every std::uint8_t value is a valid Status object; the ones without an enumerator must
  // still give a usable string. (Fails, as a reminder, when an enumerator is added above 9
  // without being added to the list above.)
  for (int v = static_cast<int>(all_statuses().size()); v <= 255; ++v) {
    const char* name = to_string(static_cast<Status>(static_cast<std::uint8_t>(v)));
    REQUIRE(name != nullptr);
    CHECK(std::string(name) == "Unknown");
  }
}

TEST_CASE("to_string is constexpr and noexcept", "[core][status]") {
  constexpr const char* name = to_string(Status::NotStabilizable);
  STATIC_REQUIRE(name[0] == 'N');
  STATIC_REQUIRE(noexcept(to_string(Status::Ok)));
  CHECK(std::string(name) == "NotStabilizable");
}
