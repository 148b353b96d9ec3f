#pragma once
// The command-line plumbing every benchmark program shares: option values and a main that
// turns an exception into a message and exit status 1.

#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>

namespace granary::bench {

/// The value after option argv[i], advancing i; std::runtime_error when it is missing.
inline std::string option_value(int argc, char** argv, int& i) {
    if (i + 1 >= argc) {
        throw std::runtime_error(std::string(argv[i]) + " needs a value");
    }
    return argv[++i];
}

/// run(argc, argv), with an exception reported as "<program>: <what>" and exit status 1.
template <typename Run>
int run_guarded(const char* program, Run run, int argc, char** argv) {
    try {
        return run(argc, argv);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: %s\n", program, e.what());
        return 1;
    }
}

}  // namespace granary::bench
