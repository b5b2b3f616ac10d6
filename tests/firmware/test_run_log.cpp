// The run log: rows pre-allocated, no growth past N, CSV with a header naming units, written
// with the rows up to a stop.
#include "trbc/app/run_log.hpp"

#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

TEST_CASE("run log: pre-allocated rows, full log drops and counts", "[firmware][run_log]") {
  auto made = trbc::app::RunLog::make(3);
  REQUIRE(made.ok());
  auto& log = made.value();
  CHECK(log.capacity() == 3);
  trbc::app::RunLogRow row;
  for (int i = 0; i < 3; ++i) {
    row.k = i;
    CHECK(log.push(row));
  }
  CHECK_FALSE(log.push(row));
  CHECK(log.size() == 3);
  CHECK(log.dropped() == 1);
  CHECK(log[2].k == 2);
  CHECK_FALSE(trbc::app::RunLog::make(100'000'000).ok());
}

TEST_CASE("run log: CSV header with units, degrees in the file", "[firmware][run_log]") {
  auto log = trbc::app::RunLog::make(10).value();
  trbc::app::RunLogRow row;
  row.k = 7;
  row.t = 0.14;
  row.theta1 = 3.14159265358979323846 / 18;  // 10 deg
  row.f_cmd[0] = 1.7;
  row.esc_us[1] = 1450.25;
  row.clamped = 5;
  log.push(row);
  const std::string csv = log.csv();
  std::istringstream in(csv);
  std::string header, line;
  std::getline(in, header);
  std::getline(in, line);
  CHECK(header.rfind("k,t_s,theta1_deg,theta2_deg,theta4_deg,theta1_dot_dps,", 0) == 0);
  CHECK(header.find("f1_cmd_N") != std::string::npos);
  CHECK(header.find("esc1_us") != std::string::npos);
  CHECK(header.find("compute_us,latency_us") != std::string::npos);
  CHECK(line.rfind("7,0.140000,10,", 0) == 0);
  CHECK(line.find(",1.7,") != std::string::npos);
  CHECK(line.find(",1450.250,") != std::string::npos);
  std::size_t commas_h = 0, commas_l = 0;
  for (char c : header) commas_h += c == ',';
  for (char c : line) commas_l += c == ',';
  CHECK(commas_h == commas_l);
}

TEST_CASE("run log: written to a file, errors name the file", "[firmware][run_log]") {
  auto log = trbc::app::RunLog::make(4).value();
  trbc::app::RunLogRow row;
  log.push(row);
  log.push(row);
  const std::string path = "/tmp/trbc_test_run_log.csv";
  REQUIRE(log.write_csv(path).ok());
  std::ifstream f(path);
  int lines = 0;
  for (std::string l; std::getline(f, l);) ++lines;
  CHECK(lines == 3);  // header + the 2 rows up to the "stop"
  std::remove(path.c_str());
  const auto bad = log.write_csv("/nonexistent-dir/x.csv");
  REQUIRE_FALSE(bad.ok());
  CHECK(std::string(bad.message()).rfind("log /nonexistent-dir/x.csv: cannot open", 0) == 0);
}

namespace {
std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}
bool exists(const std::string& path) { return std::ifstream(path).good(); }
}  // namespace

TEST_CASE("log file: a path that cannot be written fails at open, naming it", "[firmware][run_log]") {
  // Under a regular file: ENOTDIR even for root (CI runs as root, so no permission test).
  for (const std::string bad : {"/dev/null/x.csv", "/nonexistent-dir/x.csv"}) {
    const auto f = trbc::app::LogFile::open(bad, 1000);
    REQUIRE_FALSE(f.ok());
    CHECK(std::string(f.message()).rfind("log " + bad + ": cannot open for writing (", 0) == 0);
    CHECK(trbc::app::LogFile::probe(bad).rfind("log " + bad + ": cannot open for writing (", 0) ==
          0);
  }
  // A directory is not a log file either.
  CHECK_FALSE(trbc::app::LogFile::open("/tmp", 0).ok());
}

TEST_CASE("log file: opened at start-up, replaced at the end, removed when never written",
          "[firmware][run_log]") {
  const std::string path = "/tmp/trbc_test_log_file.csv";
  std::remove(path.c_str());
  {  // A run that never started leaves no file.
    auto f = trbc::app::LogFile::open(path, 256 * 1000);
    REQUIRE(f.ok());
    CHECK(exists(path));
    CHECK(slurp(path).empty());  // space reserved, size unchanged (FALLOC_FL_KEEP_SIZE)
  }
  CHECK_FALSE(exists(path));
  {  // An existing log stays as it was until the run's log replaces it, whatever its length.
    std::ofstream(path) << std::string(5000, 'x');
    auto f = trbc::app::LogFile::open(path, 100);
    REQUIRE(f.ok());
    CHECK(slurp(path) == std::string(5000, 'x'));
    REQUIRE(f.value().replace("k,t_s\n0,0.000000\n").ok());
    CHECK(slurp(path) == "k,t_s\n0,0.000000\n");
  }
  CHECK(slurp(path) == "k,t_s\n0,0.000000\n");  // written: kept after the LogFile goes
  // The dry run's probe modifies nothing and leaves no new file.
  CHECK(trbc::app::LogFile::probe(path).empty());
  CHECK(slurp(path) == "k,t_s\n0,0.000000\n");
  std::remove(path.c_str());
  CHECK(trbc::app::LogFile::probe(path).empty());
  CHECK_FALSE(exists(path));
}

TEST_CASE("log file: the run log's CSV through an opened file", "[firmware][run_log]") {
  const std::string path = "/tmp/trbc_test_log_file_b.csv";
  auto log = trbc::app::RunLog::make(4).value();
  trbc::app::RunLogRow row;
  log.push(row);
  auto f = trbc::app::LogFile::open(path, (log.capacity() + 1) * 256);
  REQUIRE(f.ok());
  REQUIRE(f.value().replace(log.csv()).ok());
  CHECK(slurp(path) == log.csv());
  std::remove(path.c_str());
}
