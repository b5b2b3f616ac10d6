#pragma once

// A small JSON reader for the test vectors in tests/data (objects, arrays, numbers, strings,
// true/false/null). Test-only: it reports malformed input with a message, never crashes.

#include <cctype>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace tiltctl_test {

struct Json {
  enum class Kind { Null, Bool, Number, String, Array, Object } kind = Kind::Null;
  bool boolean = false;
  double number = 0.0;
  std::string string;
  std::vector<Json> array;
  std::map<std::string, Json> object;

  bool has(const std::string& key) const { return kind == Kind::Object && object.count(key) > 0; }
  const Json& operator[](const std::string& key) const {
    auto it = object.find(key);
    if (kind != Kind::Object || it == object.end()) throw std::runtime_error("no key " + key);
    return it->second;
  }
  const Json& operator[](std::size_t i) const { return array.at(i); }
  std::size_t size() const { return kind == Kind::Array ? array.size() : object.size(); }

  /// A rectangular array of arrays of numbers as a matrix (a flat array is a column vector).
  Eigen::MatrixXd matrix() const {
    if (kind != Kind::Array) throw std::runtime_error("not an array");
    if (array.empty()) return Eigen::MatrixXd(0, 0);
    if (array[0].kind == Kind::Number) {
      Eigen::MatrixXd v(static_cast<Eigen::Index>(array.size()), 1);
      for (std::size_t i = 0; i < array.size(); ++i)
        v(static_cast<Eigen::Index>(i), 0) = array[i].number;
      return v;
    }
    const auto rows = static_cast<Eigen::Index>(array.size());
    const auto cols = static_cast<Eigen::Index>(array[0].array.size());
    Eigen::MatrixXd M(rows, cols);
    for (Eigen::Index i = 0; i < rows; ++i) {
      const auto& row = array[static_cast<std::size_t>(i)];
      if (static_cast<Eigen::Index>(row.array.size()) != cols) throw std::runtime_error("ragged");
      for (Eigen::Index j = 0; j < cols; ++j)
        M(i, j) = row.array[static_cast<std::size_t>(j)].number;
    }
    return M;
  }
  /// Eigenvalues stored as [re, im] pairs (or plain reals) as a complex vector.
  Eigen::VectorXcd complex_vector() const {
    Eigen::VectorXcd v(static_cast<Eigen::Index>(array.size()));
    for (std::size_t i = 0; i < array.size(); ++i) {
      const auto& e = array[i];
      v(static_cast<Eigen::Index>(i)) =
          e.kind == Kind::Number ? std::complex<double>(e.number, 0.0)
                                 : std::complex<double>(e.array.at(0).number, e.array.at(1).number);
    }
    return v;
  }
};

class JsonParser {
 public:
  explicit JsonParser(const std::string& text) : s_(text) {}
  Json parse() {
    Json v = value();
    ws();
    if (i_ != s_.size()) fail("trailing characters");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("JSON: " + what + " at offset " + std::to_string(i_));
  }
  void ws() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  bool eat(char c) {
    ws();
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  void expect(char c) {
    if (!eat(c)) fail(std::string("expected '") + c + "'");
  }
  Json value() {
    ws();
    if (i_ >= s_.size()) fail("unexpected end");
    Json v;
    const char c = s_[i_];
    if (c == '{') {
      ++i_;
      v.kind = Json::Kind::Object;
      if (eat('}')) return v;
      do {
        ws();
        std::string key = str();
        expect(':');
        v.object[key] = value();
      } while (eat(','));
      expect('}');
    } else if (c == '[') {
      ++i_;
      v.kind = Json::Kind::Array;
      if (eat(']')) return v;
      do v.array.push_back(value());
      while (eat(','));
      expect(']');
    } else if (c == '"') {
      v.kind = Json::Kind::String;
      v.string = str();
    } else if (s_.compare(i_, 4, "true") == 0) {
      v.kind = Json::Kind::Bool, v.boolean = true, i_ += 4;
    } else if (s_.compare(i_, 5, "false") == 0) {
      v.kind = Json::Kind::Bool, i_ += 5;
    } else if (s_.compare(i_, 4, "null") == 0) {
      i_ += 4;
    } else {
      const char* begin = s_.c_str() + i_;
      char* end = nullptr;
      v.kind = Json::Kind::Number;
      v.number = std::strtod(begin, &end);
      if (end == begin) fail("bad value");
      i_ += static_cast<std::size_t>(end - begin);
    }
    return v;
  }
  std::string str() {
    if (i_ >= s_.size() || s_[i_] != '"') fail("expected a string");
    ++i_;
    std::string out;
    while (i_ < s_.size() && s_[i_] != '"') {
      if (s_[i_] == '\\' && i_ + 1 < s_.size()) ++i_;
      out += s_[i_++];
    }
    if (i_ >= s_.size()) fail("unterminated string");
    ++i_;
    return out;
  }
  const std::string& s_;
  std::size_t i_ = 0;
};

/// Reads tests/data/<relative_path> as JSON.
inline Json load_json(const std::string& relative_path) {
  const std::string path = std::string(TILTCTL_TEST_DATA_DIR) + "/" + relative_path;
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  return JsonParser(text).parse();
}

/// The entry of tests/data/thesis_gains.json named `name`.
inline Json thesis_case(const std::string& name) {
  static const Json all = load_json("thesis_gains.json");
  for (const auto& v : all["vectors"].array) {
    if (v["name"].string == name) return v;
  }
  throw std::runtime_error("no thesis case " + name);
}

}  // namespace tiltctl_test
