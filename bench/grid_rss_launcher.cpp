// Runs a program and writes its peak RSS and CPU time to a file:
//
//   grid_rss_launcher [--one-cpu] REPORT PROGRAM ARGS...
//
// REPORT gets "max_rss_kib user_s system_s" of PROGRAM alone; the exit status is PROGRAM's.
// --one-cpu runs PROGRAM on the first CPU it may use, so that TBB starts one thread: CPU time
// like for like with a single-threaded tool.
// Why a launcher: Linux keeps, in a process's ru_maxrss, the peak of the address space it
// replaced at exec, and posix_spawn's child shares its parent's until then, so a child spawned
// by the benchmark itself (hundreds of MB after VTK and OpenVDB ran) reports the benchmark's peak.
// This program is small; its child inherits only its few MB.
#include <sched.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstring>

extern char** environ;

int main(int argc, char** argv) {
    if (argc > 1 && std::strcmp(argv[1], "--one-cpu") == 0) {
        cpu_set_t allowed;
        CPU_ZERO(&allowed);
        if (sched_getaffinity(0, sizeof allowed, &allowed) != 0) {
            return 127;
        }
        int first = 0;
        while (first < CPU_SETSIZE && !CPU_ISSET(first, &allowed)) {
            ++first;
        }
        cpu_set_t one;
        CPU_ZERO(&one);
        CPU_SET(first, &one);
        if (sched_setaffinity(0, sizeof one, &one) != 0) {  // the child inherits it
            return 127;
        }
        --argc;
        ++argv;
    }
    if (argc < 3) {
        std::fprintf(stderr, "usage: grid_rss_launcher [--one-cpu] REPORT PROGRAM ARGS...\n");
        return 2;
    }
    pid_t pid = 0;
    if (posix_spawn(&pid, argv[2], nullptr, nullptr, argv + 2, environ) != 0) {
        std::fprintf(stderr, "grid_rss_launcher: cannot start %s\n", argv[2]);
        return 127;
    }
    int status = 0;
    rusage usage{};
    if (wait4(pid, &status, 0, &usage) != pid) {
        return 127;
    }
    std::FILE* report = std::fopen(argv[1], "w");
    if (report == nullptr) {
        return 127;
    }
    std::fprintf(
        report, "%ld %ld.%06ld %ld.%06ld\n", usage.ru_maxrss,
        static_cast<long>(usage.ru_utime.tv_sec), static_cast<long>(usage.ru_utime.tv_usec),
        static_cast<long>(usage.ru_stime.tv_sec), static_cast<long>(usage.ru_stime.tv_usec));
    std::fclose(report);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}
