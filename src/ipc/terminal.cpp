// Terminal keys: the saved termios lives in a static so the signal handlers and atexit can put
// it back without touching anything that is not async-signal-safe.
#include "ipc/terminal.h"

#include <poll.h>
#include <signal.h>
#include <termios.h>
#include <unistd.h>

#include <cstdlib>
#include <iterator>

namespace tessera {

namespace {

termios g_saved;
volatile sig_atomic_t g_have_saved = 0;
constexpr int kFatal[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT};
struct sigaction g_old_actions[5];

void fatal_handler(int sig) {
    restore_terminal();
    // Default disposition and re-raise, so the exit status and core dump are the crash's own.
    signal(sig, SIG_DFL);
    raise(sig);
}

void restore_at_exit() { restore_terminal(); }

}  // namespace

void restore_terminal() {
    if (g_have_saved) tcsetattr(STDIN_FILENO, TCSANOW, &g_saved);
}

TerminalKeys::TerminalKeys(std::function<void(char)> on_key) : on_key_(std::move(on_key)) {
    if (!isatty(STDIN_FILENO) || tcgetattr(STDIN_FILENO, &g_saved) != 0) return;
    termios raw = g_saved;
    raw.c_lflag &= tcflag_t(~(ICANON | ECHO));
    raw.c_cc[VMIN] = 1;
    raw.c_cc[VTIME] = 0;
    static bool at_exit_registered = false;
    if (!at_exit_registered) {
        std::atexit(restore_at_exit);
        at_exit_registered = true;
    }
    g_have_saved = 1;
    for (size_t i = 0; i < std::size(kFatal); ++i) {
        struct sigaction sa {};
        sa.sa_handler = fatal_handler;
        sigemptyset(&sa.sa_mask);
        sa.sa_flags = SA_RESETHAND;
        sigaction(kFatal[i], &sa, &g_old_actions[i]);
    }
    if (tcsetattr(STDIN_FILENO, TCSANOW, &raw) != 0) {
        g_have_saved = 0;
        return;
    }
    active_ = true;
    thread_ = std::thread([this] {
        while (!done_.load()) {
            pollfd pfd{STDIN_FILENO, POLLIN, 0};
            if (poll(&pfd, 1, 100) != 1) continue;
            char c = 0;
            const ssize_t n = read(STDIN_FILENO, &c, 1);
            if (n <= 0) {
                if (n == 0) return;  // end of input: no more keys
                continue;
            }
            on_key_(c);
        }
    });
}

TerminalKeys::~TerminalKeys() {
    done_.store(true);
    if (thread_.joinable()) thread_.join();
    if (active_) {
        restore_terminal();
        g_have_saved = 0;
        for (size_t i = 0; i < std::size(kFatal); ++i) {
            sigaction(kFatal[i], &g_old_actions[i], nullptr);
        }
    }
}

}  // namespace tessera
