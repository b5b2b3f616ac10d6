// Tests of tiltctl/core/result.hpp: Result<T> ok/failure semantics, detail::format,
// detail::forward_failure and detail::relabel_failure.

#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include <catch2/catch.hpp>

#include "tiltctl/core/result.hpp"

using tiltctl::Result;
using tiltctl::Status;
namespace detail = tiltctl::detail;

TEST_CASE("A Result built from a value is ok with an empty message", "[core][result]") {
  const Result<int> r = 42;  // implicit, so that design functions can `return value;`
  CHECK(r.ok());
  CHECK(r.status() == Status::Ok);
  REQUIRE(r.message() != nullptr);
  CHECK(std::string(r.message()).empty());
  CHECK(r.value() == 42);

  Result<std::vector<double>> v(std::vector<double>{1.0, 2.0, 3.0});
  REQUIRE(v.ok());
  v.value().push_back(4.0);  // the non-const accessor gives the stored value
  CHECK(v.value() == std::vector<double>{1.0, 2.0, 3.0, 4.0});
  STATIC_REQUIRE(std::is_same<decltype(v.value()), std::vector<double>&>::value);
  STATIC_REQUIRE(
      std::is_same<decltype(static_cast<const Result<int>&>(r).value()), const int&>::value);
  STATIC_REQUIRE(noexcept(r.ok()));
  STATIC_REQUIRE(noexcept(r.status()));
  STATIC_REQUIRE(noexcept(r.message()));
}

TEST_CASE("A failed Result keeps status and message and holds T{}", "[core][result]") {
  const auto r = Result<int>::failure(Status::Singular, "solve: R + B'PB is singular");
  CHECK_FALSE(r.ok());
  CHECK(r.status() == Status::Singular);
  REQUIRE(r.message() != nullptr);
  CHECK(std::string(r.message()) == "solve: R + B'PB is singular");
  CHECK(r.value() == 0);

  const auto s = Result<std::string>::failure(Status::InvalidArgument, "x");
  CHECK(s.status() == Status::InvalidArgument);
  CHECK(s.value().empty());

  // A failure with an empty message still has a non-null message.
  const auto e = Result<double>::failure(Status::NotConverged, "");
  CHECK_FALSE(e.ok());
  REQUIRE(e.message() != nullptr);
  CHECK(std::string(e.message()).empty());
}

TEST_CASE("ok() is true exactly for Status::Ok", "[core][result]") {
  const Status failures[] = {Status::InvalidArgument, Status::NotStabilizable,
                             Status::NotDetectable,   Status::Singular,
                             Status::NotConverged,    Status::Infeasible,
                             Status::MaxIterations,   Status::Cycling,
                             Status::NonConvex};
  for (Status s : failures) {
    const auto r = Result<int>::failure(s, "m");
    CHECK_FALSE(r.ok());
    CHECK(r.status() == s);
  }
}

TEST_CASE("Copies and moves of a Result keep status and message", "[core][result]") {
  const auto r = Result<std::vector<int>>::failure(Status::Infeasible, "qp: infeasible");
  const Result<std::vector<int>> copy = r;  // NOLINT(performance-unnecessary-copy-initialization)
  CHECK(copy.status() == Status::Infeasible);
  CHECK(std::string(copy.message()) == "qp: infeasible");

  Result<std::vector<int>> src(std::vector<int>(3, 7));
  const Result<std::vector<int>> moved = std::move(src);
  CHECK(moved.ok());
  CHECK(moved.value() == std::vector<int>(3, 7));
}

TEST_CASE("Result works with a move-only value type", "[core][result]") {
  Result<std::unique_ptr<int>> r(std::make_unique<int>(5));
  REQUIRE(r.ok());
  REQUIRE(r.value() != nullptr);
  CHECK(*r.value() == 5);
  const auto f = Result<std::unique_ptr<int>>::failure(Status::Singular, "no");
  CHECK(f.value() == nullptr);
  CHECK(f.status() == Status::Singular);
}

TEST_CASE("detail::format formats like printf", "[core][result]") {
  CHECK(detail::format("%s(%ld,%ld) is %s", "Q", 2L, 3L, "NaN") == "Q(2,3) is NaN");
  CHECK(detail::format("%d%%", 5) == "5%");
  CHECK(detail::format("Ts = %g s", 0.02) == "Ts = 0.02 s");
  CHECK(detail::format("%.3g", 1.0 / 3.0) == "0.333");
  CHECK(detail::format("%s", "").empty());
  CHECK(detail::format("no arguments") == "no arguments");
  // Long output is not truncated and carries no trailing NUL.
  const std::string big(1000, 'x');
  const std::string out = detail::format("[%s]", big.c_str());
  CHECK(out.size() == 1002);
  CHECK(out == "[" + big + "]");
}

TEST_CASE("detail::forward_failure keeps the status and prefixes the context",
          "[core][result]") {
  const auto inner = Result<double>::failure(Status::NotStabilizable, "solve_dare: mode 2");

  const Result<std::string> plain = detail::forward_failure<std::string>(inner);
  CHECK_FALSE(plain.ok());
  CHECK(plain.status() == Status::NotStabilizable);
  CHECK(std::string(plain.message()) == "solve_dare: mode 2");
  CHECK(plain.value().empty());

  const auto ctx = detail::forward_failure<int>(inner, "design_lqr");
  CHECK(ctx.status() == Status::NotStabilizable);
  CHECK(std::string(ctx.message()) == "design_lqr: solve_dare: mode 2");

  STATIC_REQUIRE(
      std::is_same<decltype(detail::forward_failure<int>(inner)), Result<int>>::value);
}

TEST_CASE("detail::relabel_failure swaps the function name at the front", "[core][result]") {
  const auto inner =
      Result<int>::failure(Status::InvalidArgument, "solve_dare: Q is not symmetric");

  SECTION("the prefix is replaced") {
    const auto r = detail::relabel_failure<double>(inner, "solve_dare", "design_lqr");
    CHECK_FALSE(r.ok());
    CHECK(r.status() == Status::InvalidArgument);
    CHECK(std::string(r.message()) == "design_lqr: Q is not symmetric");
    CHECK(r.value() == 0.0);
  }
  SECTION("a message without the prefix gets the new one added") {
    const auto r = detail::relabel_failure<double>(inner, "place", "design_lqr");
    CHECK(std::string(r.message()) == "design_lqr: solve_dare: Q is not symmetric");
  }
  SECTION("only a whole 'name: ' prefix counts") {
    const auto r = detail::relabel_failure<double>(inner, "solve", "x");
    CHECK(std::string(r.message()) == "x: solve_dare: Q is not symmetric");
    const auto s = detail::relabel_failure<double>(inner, "solve_dare:", "x");
    CHECK(std::string(s.message()) == "x: solve_dare: Q is not symmetric");
  }
  SECTION("only the first prefix is removed") {
    const auto twice = Result<int>::failure(Status::Singular, "a: a: b");
    const auto r = detail::relabel_failure<int>(twice, "a", "c");
    CHECK(r.status() == Status::Singular);
    CHECK(std::string(r.message()) == "c: a: b");
  }
  SECTION("a message equal to the bare name is not shortened") {
    const auto bare = Result<int>::failure(Status::Singular, "a");
    CHECK(std::string(detail::relabel_failure<int>(bare, "a", "c").message()) == "c: a");
  }
}
