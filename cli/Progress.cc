#include "Progress.h"

#include <unistd.h>
#include <csignal>
#include <cstdio>

namespace vdbnoise::cli {

namespace {

volatile std::sig_atomic_t gInterrupted = 0;

extern "C" void onInterrupt(int)
{
    gInterrupted = 1;
}

}  // namespace

void installInterruptHandler()
{
    struct sigaction action {};
    action.sa_handler = onInterrupt;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, nullptr);
}

bool interruptRequested()
{
    return gInterrupted != 0;
}

ProgressBar::ProgressBar(bool quiet) : mEnabled(!quiet && ::isatty(STDERR_FILENO)) {}

void ProgressBar::start(const char* name)
{
    mName = name ? name : "";
    mLast = -1;
    draw(0);
}

void ProgressBar::end()
{
    if (!mEnabled) return;
    draw(100);
    std::fputc('\n', stderr);
}

bool ProgressBar::wasInterrupted(int percent)
{
    if (percent >= 0 && percent != mLast.load(std::memory_order_relaxed)) draw(percent);
    return interruptRequested();
}

void ProgressBar::draw(int percent)
{
    if (!mEnabled) return;
    std::unique_lock<std::mutex> lock(mMutex, std::try_to_lock);
    if (!lock.owns_lock() || percent <= mLast) return;
    mLast = percent;
    constexpr int kWidth = 40;
    const int filled = percent * kWidth / 100;
    std::fprintf(stderr, "\r%-10s [%.*s%*s] %3d%%", mName.c_str(), filled,
                 "########################################", kWidth - filled, "", percent);
    std::fflush(stderr);
}

}  // namespace vdbnoise::cli
