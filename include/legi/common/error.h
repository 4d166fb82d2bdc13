// Errors that the command line maps to exit codes.
#pragma once

#include <stdexcept>
#include <string>

namespace legi {

// `text` on one printable line: control characters (a newline or escape sequence in a file's
// text, key or name) written as \n, \r, \t or \xNN.
inline std::string OneLine(const std::string& text) {
  static const char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    auto u = static_cast<unsigned char>(c);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else if (u < 0x20 || u == 0x7f) {
      out += std::string("\\x") + kHex[u >> 4] + kHex[u & 0xf];
    } else {
      out += c;
    }
  }
  return out;
}

// Bad input from a user's file or option: exit code 2, one line naming the file and the key.
// file() and key() are as given; what() is on one line (OneLine).
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& file, const std::string& key, const std::string& what)
      : std::runtime_error(OneLine(file + (key.empty() ? "" : ": " + key) + ": " + what)),
        file_(file), key_(key) {}
  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }

 private:
  std::string file_;
  std::string key_;
};

// A run that could not complete (simulation blew up, GL failed): recorded, not a user error.
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace legi
