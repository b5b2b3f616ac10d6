#pragma once
// A throw-away directory tree for the PosixSysfs ("fakeroot") tests of the hardware layer:
// files, directories and symlinks under a fresh temporary root, removed at the end of a test.
#include <ftw.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace trbc_hw_test {

class FakeTree {
 public:
  FakeTree() {
    char tmpl[] = "/tmp/trbc-hw-XXXXXX";
    const char* d = ::mkdtemp(tmpl);
    root_ = d != nullptr ? d : "";
  }
  FakeTree(const FakeTree&) = delete;
  FakeTree& operator=(const FakeTree&) = delete;
  ~FakeTree() {
    if (!root_.empty()) {
      ::nftw(
          root_.c_str(), [](const char* p, const struct stat*, int, FTW*) { return ::remove(p); },
          16, FTW_DEPTH | FTW_PHYS);
    }
  }

  const std::string& root() const { return root_; }
  std::string host(const std::string& board_path) const { return root_ + board_path; }

  void mkdirs(const std::string& board_dir) const {
    std::string p = root_;
    std::size_t i = 1;
    while (i <= board_dir.size()) {
      std::size_t j = board_dir.find('/', i);
      if (j == std::string::npos) j = board_dir.size();
      p += "/" + board_dir.substr(i, j - i);
      ::mkdir(p.c_str(), 0755);
      i = j + 1;
    }
  }
  void file(const std::string& board_path, const std::string& text = "") const {
    mkdirs(board_path.substr(0, board_path.find_last_of('/')));
    std::ofstream(host(board_path), std::ios::binary) << text;
  }
  void symlink(const std::string& board_path, const std::string& target) const {
    mkdirs(board_path.substr(0, board_path.find_last_of('/')));
    (void)::symlink(target.c_str(), host(board_path).c_str());
  }
  std::string read(const std::string& board_path) const {
    std::ifstream in(host(board_path), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  bool remove(const std::string& board_path) const {
    return ::remove(host(board_path).c_str()) == 0;
  }

 private:
  std::string root_;
};

}  // namespace trbc_hw_test
