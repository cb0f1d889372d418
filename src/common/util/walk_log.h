// The --trace-pixel walk log: one printf-formatted line per event of a traversal.
#pragma once

#include <cstdio>
#include <string>

namespace setmpi {

constexpr char kAxisName[3] = {'x', 'y', 'z'};

// Appends a line to the walk log (only called when one is attached).
template <typename... Args>
void Log(std::string* log, const char* format, Args... args) {
    char line[256];
    if constexpr (sizeof...(Args) == 0) {
        std::snprintf(line, sizeof line, "%s", format);  // no '%' to expand (-Wformat-security)
    } else {
        std::snprintf(line, sizeof line, format, args...);
    }
    *log += line;
    *log += '\n';
}

}  // namespace setmpi
