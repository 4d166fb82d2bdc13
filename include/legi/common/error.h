// Errors that the command line maps to exit codes.
#pragma once

#include <stdexcept>
#include <string>

namespace legi {

// Bad input from a user's file or option: exit code 2, one line naming the file and the key.
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& file, const std::string& key, const std::string& what)
      : std::runtime_error(file + (key.empty() ? "" : ": " + key) + ": " + what),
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
