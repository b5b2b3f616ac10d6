// The lock file: one holder at a time; the second is refused naming the file and the holder's
// PID; released on destruction.
#include "trbc/app/pid_lock.hpp"

#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>
#include <string>

#include <unistd.h>

TEST_CASE("pid lock: a second instance is refused naming the holder", "[firmware][pid_lock]") {
  const std::string path = "/tmp/trbc_test_pid_lock." + std::to_string(::getpid());
  {
    auto first = trbc::app::PidLock::acquire(path);
    REQUIRE(first.ok());
    CHECK(first.value().held());
    std::ifstream f(path);
    long pid = 0;
    f >> pid;
    CHECK(pid == static_cast<long>(::getpid()));
    const auto second = trbc::app::PidLock::acquire(path);
    REQUIRE_FALSE(second.ok());
    const std::string m = second.message();
    CHECK(m == "lock file " + path + " is held by process " + std::to_string(::getpid()) +
                   " (another trbc-bench drives these outputs); stop it first");
    trbc::app::PidLock moved = std::move(first.value());
    CHECK(moved.held());
    CHECK_FALSE(trbc::app::PidLock::acquire(path).ok());
  }
  // Released: the next instance gets it.
  auto again = trbc::app::PidLock::acquire(path);
  CHECK(again.ok());
  again.value().release();
  CHECK_FALSE(again.value().held());
  std::remove(path.c_str());
  const auto bad = trbc::app::PidLock::acquire("/nonexistent-dir/lock");
  REQUIRE_FALSE(bad.ok());
  CHECK(std::string(bad.message()).rfind("lock file /nonexistent-dir/lock: cannot open", 0) == 0);
}
