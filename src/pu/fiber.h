// Cooperative fibers: a processor unit traces each start ray's intensity tree on a fiber, so
// the shading recursion (render/shade.cpp) runs unchanged and simply pauses where a ray waits
// for object lists from the AUs; the PU meanwhile runs the other trees. One thread runs all
// fibers of a PU; a fiber gives the processor back only by Yield, and never resumes another.
//
// The switch saves the callee-saved registers and the SSE/x87 control words and swaps stacks
// (x86-64 System V, some 10 ns). All fibers of a thread run on one stack: a fiber that yields
// has its frames copied out to a buffer of its own and back in, at the same addresses, before
// it resumes (fiber.cpp says why). Elsewhere, and under AddressSanitizer, each fiber has a
// stack of its own and the switch is ucontext's, which also saves the signal mask with a
// system call (some 350 ns a round trip here, measured by a loop of swapcontext).
#pragma once

#include <cstddef>
#include <exception>
#include <functional>
#include <memory>

namespace setmpi {

class Fiber {
public:
    // stackBytes: the most stack the body may use (the thread's run stack grows to the
    // largest asked for while no fiber is live).
    explicit Fiber(size_t stackBytes = 256 * 1024);
    ~Fiber();
    Fiber(const Fiber&) = delete;
    Fiber& operator=(const Fiber&) = delete;

    // Gives the fiber a new body (it must be idle: never started, or finished).
    void Start(std::function<void()> body);
    // Runs the fiber until it yields or finishes; rethrows what its body threw.
    void Resume();
    bool Finished() const { return finished_; }
    // From inside a running fiber: back to whoever resumed it.
    static void Yield();
    // Asks the caches for the first `bytes` of a suspended fiber's saved frames, which Resume
    // copies in, so a scheduler can fetch the next fiber's frames while it runs this one (a
    // PU's fibers are thousands, their frames cold by the time they run again). A no-op
    // without the assembly switch.
    void Prefetch(size_t bytes) const;
    // The fiber running now, or null on the scheduler's own stack.
    static Fiber* Current();

private:
    struct Context;
    static void Entry(Fiber* self);

    // Grows the buffer the frames are copied out to (assembly switch) to hold `bytes`.
    void SaveRoom(size_t bytes);

    std::unique_ptr<char[]> stack_;  // the ucontext fallback's own stack
    size_t stackBytes_;
    std::unique_ptr<char[]> saved_;  // the assembly switch's copy of the frames in use
    size_t savedCapacity_ = 0, savedBytes_ = 0;
    std::unique_ptr<Context> ctx_;
    void* savedSp_ = nullptr;  // where on the run stack its frames go back (assembly switch)
    std::function<void()> body_;
    std::exception_ptr error_;
    bool finished_ = true;
};

}  // namespace setmpi
