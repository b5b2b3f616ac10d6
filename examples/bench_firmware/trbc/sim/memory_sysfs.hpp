#pragma once
/// \file
/// `MemorySysfs`: an in-memory sysfs tree behind the sysfs seam, for tests and the simulated
/// bench. Files, directories (implied by the paths of what they hold) and symlinks (relative
/// or absolute targets, followed as the kernel follows them). A file holds a plain value
/// (fixed capacity, `value_capacity` bytes) or has hooks, so kernel behaviour can be modelled:
/// `on_write(text) → errno`, `on_read(buf, cap, len) → errno`, `on_open(writable) → errno`.
/// Building the tree allocates (design time); reads and writes through an open attribute do
/// not. An optional write log (capacity reserved up front) records every write in order,
/// across files, for tests that assert the order a driver writes in.
#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <tiltctl/core/result.hpp>

#include "trbc/hal/sysfs.hpp"

namespace trbc::sim {

/// Behaviour of a modelled attribute. Hooks run in the caller's thread, inside the write or
/// read; run-time hooks must not allocate.
struct FileHooks {
  /// The store: returns 0 to accept the text, or the errno the write fails with.
  std::function<int(std::string_view text)> on_write;
  /// The show: fills buf (at most cap − 1 bytes; NUL added by the caller), sets len; errno.
  std::function<int(char* buf, std::size_t cap, std::size_t& len)> on_read;
  /// Called by open(): 0 or the errno open fails with (e.g. EACCES before udev ran).
  std::function<int(bool writable)> on_open;
  /// Whether an accepted write replaces the stored value (shown when there is no on_read).
  bool store_written = true;
};

/// One entry of the write log (design-time copy).
struct MemoryWrite {
  std::string path;  ///< the file's canonical path
  std::string text;  ///< what was written
  int error = 0;     ///< 0, or the errno the write failed with
};

class MemorySysfs final : public hal::Sysfs {
 public:
  /// Bytes a plain value holds (including room for the NUL of a read).
  static constexpr std::size_t value_capacity = 64;

  MemorySysfs() = default;
  MemorySysfs(const MemorySysfs&) = delete;
  MemorySysfs& operator=(const MemorySysfs&) = delete;

  // --- building the tree (design time) ------------------------------------------------------

  /// Adds (or replaces) a plain file holding `value` (truncated to value_capacity − 1 bytes);
  /// its directories are created.
  void add_file(const std::string& path, std::string_view value = {}, bool writable = true) {
    add_file(path, FileHooks{}, value, writable);
  }
  /// Adds (or replaces) a file with hooks.
  void add_file(const std::string& path, FileHooks hooks, std::string_view value = {},
                bool writable = true) {
    const std::string p = canonical_parent(path);
    Node& n = make_node(p, Kind::File);
    n.hooks = std::move(hooks);
    n.writable = writable;
    store(n, value);
  }
  /// Adds a directory (and its parents).
  void add_dir(const std::string& path) { make_node(canonical_parent(path), Kind::Dir); }
  /// Adds a symlink whose target is `target` (relative to the link's directory, or absolute).
  void add_symlink(const std::string& path, const std::string& target) {
    Node& n = make_node(canonical_parent(path), Kind::Symlink);
    n.target = target;
  }
  /// Removes the entry and everything below it. Attributes already open then fail with
  /// ENODEV, as kernfs does for a removed attribute. \return false when it did not exist.
  bool remove(const std::string& path) {
    const std::string p = resolve(path, false);
    auto it = nodes_.find(p);
    if (it == nodes_.end()) return false;
    const std::string prefix = p + "/";
    for (auto j = nodes_.begin(); j != nodes_.end();) {
      if (j->first == p || j->first.compare(0, prefix.size(), prefix) == 0) {
        j->second->removed = true;
        graveyard_.push_back(std::move(j->second));
        j = nodes_.erase(j);
      } else {
        ++j;
      }
    }
    return true;
  }
  /// Sets a plain file's value. \return false when it is not a file.
  bool set_value(const std::string& path, std::string_view value) {
    Node* n = find(resolve(path, true));
    if (n == nullptr || n->kind != Kind::File) return false;
    store(*n, value);
    return true;
  }
  /// What a read of the file shows ("" when missing; the hook's text when it has on_read).
  std::string value(const std::string& path) const {
    const Node* n = find(resolve(path, true));
    if (n == nullptr || n->kind != Kind::File) return {};
    char buf[256];
    std::size_t len = 0;
    if (show(*n, buf, sizeof buf, len) != 0) return {};
    return std::string(buf, len);
  }
  /// Makes a file writable or read-only (for permission tests).
  bool set_writable(const std::string& path, bool writable) {
    Node* n = find(resolve(path, true));
    if (n == nullptr || n->kind != Kind::File) return false;
    n->writable = writable;
    return true;
  }

  /// Starts logging writes; `capacity` entries are reserved now (later ones are dropped and
  /// counted). Clears the log.
  void enable_write_log(std::size_t capacity) {
    log_.clear();
    log_.reserve(capacity);
    log_capacity_ = capacity;
    log_dropped_ = 0;
  }
  /// The writes so far, in order.
  std::vector<MemoryWrite> writes() const {
    std::vector<MemoryWrite> out;
    for (const LogEntry& e : log_) {
      out.push_back({e.node->path, std::string(e.text, e.len), e.error});
    }
    return out;
  }
  /// Writes not logged because the log was full.
  std::size_t write_log_dropped() const noexcept { return log_dropped_; }
  /// Empties the log (keeps its capacity).
  void clear_write_log() noexcept {
    log_.clear();
    log_dropped_ = 0;
  }

  // --- the sysfs seam ----------------------------------------------------------------------

  bool exists(const std::string& path) const override {
    const std::string p = resolve(path, false);
    return p == "/" || find(p) != nullptr;
  }

  std::vector<std::string> list(const std::string& dir) const override {
    std::vector<std::string> out;
    const std::string p = resolve(dir, true);
    const Node* d = find(p);
    if (p != "/" && (d == nullptr || d->kind != Kind::Dir)) return out;
    const std::string prefix = p == "/" ? "/" : p + "/";
    for (auto it = nodes_.lower_bound(prefix); it != nodes_.end(); ++it) {
      if (it->first.compare(0, prefix.size(), prefix) != 0) break;
      const std::string rest = it->first.substr(prefix.size());
      if (!rest.empty() && rest.find('/') == std::string::npos) out.push_back(rest);
    }
    std::sort(out.begin(), out.end());
    return out;
  }

  tiltctl::Result<std::string> read_link(const std::string& path) const override {
    const Node* n = find(resolve(path, false));
    if (n == nullptr) return fail<std::string>(path, "No such file or directory");
    if (n->kind != Kind::Symlink)
      return fail<std::string>(path, "Invalid argument (not a symlink)");
    return n->target;
  }

  tiltctl::Result<std::unique_ptr<hal::Attribute>> open(const std::string& path,
                                                        bool writable) override {
    using A = std::unique_ptr<hal::Attribute>;
    Node* n = find(resolve(path, true));
    if (n == nullptr) return fail<A>(path, "No such file or directory");
    if (n->kind == Kind::Dir) return fail<A>(path, "Is a directory");
    if (n->kind != Kind::File) return fail<A>(path, "Too many levels of symbolic links");
    if (writable && !n->writable) return fail<A>(path, "Permission denied");
    if (n->hooks.on_open) {
      const int err = n->hooks.on_open(writable);
      if (err != 0) return fail<A>(path, std::strerror(err));
    }
    return A(new Attr(this, n, writable));
  }

  std::string describe(const std::string& path) const override { return path; }

 private:
  enum class Kind { File, Dir, Symlink };
  struct Node {
    Kind kind = Kind::File;
    std::string path;
    std::string target;
    char value[value_capacity] = {};
    std::size_t len = 0;
    bool writable = true;
    bool removed = false;
    FileHooks hooks;
  };
  struct LogEntry {
    const Node* node;
    char text[value_capacity];
    std::size_t len;
    int error;
  };

  class Attr final : public hal::Attribute {
   public:
    Attr(MemorySysfs* fs, Node* node, bool writable) noexcept
        : fs_(fs), node_(node), writable_(writable) {}
    hal::IoStatus write(std::string_view text) noexcept override {
      if (node_->removed) return hal::IoStatus::failure(ENODEV, "write (removed)");
      if (!writable_) return hal::IoStatus::failure(EBADF, "write (opened read-only)");
      int err = node_->hooks.on_write ? node_->hooks.on_write(text) : 0;
      if (err == 0 && node_->hooks.store_written) {
        if (text.size() >= value_capacity) {
          err = EINVAL;
        } else {
          if (!text.empty()) std::memcpy(node_->value, text.data(), text.size());
          node_->len = text.size();
        }
      }
      fs_->log(*node_, text, err);
      return err == 0 ? hal::IoStatus::success() : hal::IoStatus::failure(err, "write");
    }
    hal::IoStatus read(char* buf, std::size_t cap, std::size_t& len) noexcept override {
      len = 0;
      if (buf == nullptr || cap == 0) return hal::IoStatus::failure(EINVAL, "read: no buffer");
      buf[0] = '\0';
      if (node_->removed) return hal::IoStatus::failure(ENODEV, "read (removed)");
      const int err = show(*node_, buf, cap, len);
      return err == 0 ? hal::IoStatus::success() : hal::IoStatus::failure(err, "read");
    }

   private:
    MemorySysfs* fs_;
    Node* node_;
    bool writable_;
  };

  static int show(const Node& n, char* buf, std::size_t cap, std::size_t& len) noexcept {
    len = 0;
    if (n.hooks.on_read) {
      const int err = n.hooks.on_read(buf, cap, len);
      if (len > cap - 1) len = cap - 1;
      buf[len] = '\0';
      return err;
    }
    len = std::min(n.len, cap - 1);
    if (len > 0) std::memcpy(buf, n.value, len);
    buf[len] = '\0';
    return 0;
  }

  static void store(Node& n, std::string_view v) noexcept {
    n.len = std::min(v.size(), value_capacity - 1);
    if (n.len > 0) std::memcpy(n.value, v.data(), n.len);
  }

  void log(const Node& n, std::string_view text, int err) noexcept {
    if (log_.size() >= log_capacity_) {
      if (log_capacity_ > 0) ++log_dropped_;
      return;
    }
    LogEntry e{&n, {}, std::min(text.size(), value_capacity), err};
    if (e.len > 0) std::memcpy(e.text, text.data(), e.len);
    log_.push_back(e);  // within the reserved capacity: no allocation
  }

  template <class T>
  tiltctl::Result<T> fail(const std::string& path, const std::string& why) const {
    return tiltctl::Result<T>::failure(tiltctl::Status::InvalidArgument,
                                       describe(path) + ": " + why);
  }

  static std::vector<std::string> split(const std::string& path) {
    std::vector<std::string> out;
    std::size_t i = 0;
    while (i < path.size()) {
      std::size_t j = path.find('/', i);
      if (j == std::string::npos) j = path.size();
      if (j > i) out.push_back(path.substr(i, j - i));
      i = j + 1;
    }
    return out;
  }

  // The canonical path of `path`: ".", ".." and symlinks resolved (the last component's
  // symlink only when follow_last). A loop gives "" (nothing exists there).
  std::string resolve(const std::string& path, bool follow_last, int depth = 0) const {
    if (depth > 16) return {};
    const std::vector<std::string> parts = split(path);
    std::string cur;
    for (std::size_t i = 0; i < parts.size(); ++i) {
      const std::string& c = parts[i];
      if (c == ".") continue;
      if (c == "..") {
        const std::size_t s = cur.find_last_of('/');
        cur = s == std::string::npos ? std::string() : cur.substr(0, s);
        continue;
      }
      std::string cand = cur + "/" + c;
      const Node* n = find(cand);
      if (n != nullptr && n->kind == Kind::Symlink && (i + 1 < parts.size() || follow_last)) {
        const std::string base = !n->target.empty() && n->target[0] == '/'
                                     ? n->target
                                     : (cur.empty() ? std::string("/") : cur) + "/" + n->target;
        cand = resolve(base, true, depth + 1);
        if (cand.empty()) return {};
        if (cand == "/") cand.clear();
      }
      cur = cand;
    }
    return cur.empty() ? std::string("/") : cur;
  }

  // Canonical path of a new entry: its parent resolved (symlinks followed), its name kept.
  std::string canonical_parent(const std::string& path) const {
    const std::size_t s = path.find_last_of('/');
    const std::string parent = s == std::string::npos || s == 0 ? "/" : path.substr(0, s);
    const std::string name = s == std::string::npos ? path : path.substr(s + 1);
    const std::string p = resolve(parent, true);
    return (p == "/" ? "" : p) + "/" + name;
  }

  Node& make_node(const std::string& canon, Kind kind) {
    // Parents are directories.
    std::size_t pos = 0;
    while ((pos = canon.find('/', pos + 1)) != std::string::npos) {
      const std::string d = canon.substr(0, pos);
      if (find(d) == nullptr) {
        auto n = std::make_unique<Node>();
        n->kind = Kind::Dir;
        n->path = d;
        nodes_[d] = std::move(n);
      }
    }
    auto& slot = nodes_[canon];
    if (slot) {
      slot->removed = true;  // an open attribute of the replaced file fails with ENODEV
      graveyard_.push_back(std::move(slot));
    }
    slot = std::make_unique<Node>();
    slot->kind = kind;
    slot->path = canon;
    return *slot;
  }

  Node* find(const std::string& p) const {
    auto it = nodes_.find(p);
    return it == nodes_.end() ? nullptr : it->second.get();
  }

  std::map<std::string, std::unique_ptr<Node>> nodes_;
  std::vector<std::unique_ptr<Node>> graveyard_;  // removed nodes stay valid for open attributes
  std::vector<LogEntry> log_;
  std::size_t log_capacity_ = 0;
  std::size_t log_dropped_ = 0;
};

}  // namespace trbc::sim
