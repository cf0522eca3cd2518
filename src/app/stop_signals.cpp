// SIGINT/SIGTERM handling for renders: a handler writing to a self-pipe, and SignalWatcher's
// thread that reads it and asks the sampler to write and exit.
#include "app/stop_signals.h"

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>

namespace tessera {

namespace {

// The stop signal that arrived (0: none yet) and a self-pipe that wakes SignalWatcher. A handler
// rather than sigtimedwait alone: threads that libraries start before main() (e.g. a logging
// thread pool) do not have the signals blocked, and a process-directed signal may land on one
// of them — with a handler it is still seen, whichever thread runs it.
volatile sig_atomic_t g_stop_signal = 0;
int g_signal_pipe[2] = {-1, -1};

void on_stop_signal(int sig) {
    if (g_stop_signal == 0) g_stop_signal = sig;
    const int saved = errno;
    const char b = 1;
    if (g_signal_pipe[1] >= 0) {
        const ssize_t n = write(g_signal_pipe[1], &b, 1);  // full pipe: already woken
        (void)n;
    }
    errno = saved;
}

}  // namespace

void block_stop_signals() {
    if (g_signal_pipe[0] < 0 && pipe2(g_signal_pipe, O_CLOEXEC | O_NONBLOCK) != 0) {
        g_signal_pipe[0] = g_signal_pipe[1] = -1;
    }
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

SignalWatcher::SignalWatcher(ImageSampler& sampler) : sampler_(sampler) {
    thread_ = std::thread([this] {
        sigset_t set;
        sigemptyset(&set);
        sigaddset(&set, SIGINT);
        sigaddset(&set, SIGTERM);
        pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
        bool requested = false;
        while (!done_.load()) {
            pollfd pfd{g_signal_pipe[0], POLLIN, 0};
            poll(&pfd, g_signal_pipe[0] >= 0 ? 1 : 0, 100);
            char buf[16];
            if (g_signal_pipe[0] >= 0) {
                const ssize_t n = read(g_signal_pipe[0], buf, sizeof buf);  // drain wakeups
                (void)n;
            }
            const int sig = g_stop_signal;
            if (sig != 0 && !requested) {
                requested = true;
                signal_.store(sig);
                sampler_.request(TaskType::kWriteExit);
            }
        }
        pthread_sigmask(SIG_BLOCK, &set, nullptr);
    });
}

SignalWatcher::~SignalWatcher() {
    done_.store(true);
    if (g_signal_pipe[1] >= 0) {  // wake the poll now instead of at its 100 ms timeout
        const char b = 0;
        const ssize_t n = write(g_signal_pipe[1], &b, 1);  // a full pipe is awake already
        (void)n;
    }
    thread_.join();
}

}  // namespace tessera
