// Error types that carry what a user needs to fix the input: the file, the line, what was
// expected. main() maps InputError and UsageError to exit code 2, RuntimeFailure to 1.
#pragma once

#include <stdexcept>
#include <string>

namespace setmpi {

// Malformed or impossible input in a file: "file:line: message".
class InputError : public std::runtime_error {
public:
    // Line 0: the file as a whole (it cannot be opened, it is empty), so no line is named.
    InputError(const std::string& file, int line, const std::string& message)
        : std::runtime_error(file + (line > 0 ? ":" + std::to_string(line) : std::string()) +
                             ": " + message),
          file_(file),
          line_(line) {}
    const std::string& File() const { return file_; }
    int Line() const { return line_; }

private:
    std::string file_;
    int line_;
};

// A bad command line: unknown option, impossible value.
class UsageError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// A failure at run time that is not the user's input: I/O, memory guard, interruption.
class RuntimeFailure : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// The user pressed Ctrl-C: the run stops cleanly and writes nothing.
class Interruption : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

}  // namespace setmpi
