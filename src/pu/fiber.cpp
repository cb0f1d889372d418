#include "pu/fiber.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <stdexcept>

#if defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
#define SETMPI_FIBER_ASM 1
#else
#include <ucontext.h>
#endif

namespace setmpi {

#if SETMPI_FIBER_ASM
extern "C" void setmpi_switch_stack(void** saveSp, void* loadSp);
extern "C" void setmpi_fiber_trampoline();
// Saves rbp, rbx, r12-r15 and the MXCSR / x87 control words on the current stack, stores the
// stack pointer in *saveSp, loads loadSp and restores the same from there, then returns into
// the other context. A new fiber's stack is laid out as if it had switched away on entry to
// the trampoline, which calls Fiber::Entry(r12) through r13.
asm(R"(
    .text
    .globl setmpi_switch_stack
    .type setmpi_switch_stack, @function
setmpi_switch_stack:
    pushq %rbp
    pushq %rbx
    pushq %r12
    pushq %r13
    pushq %r14
    pushq %r15
    subq $8, %rsp
    stmxcsr (%rsp)
    fnstcw 4(%rsp)
    movq %rsp, (%rdi)
    movq %rsi, %rsp
    ldmxcsr (%rsp)
    fldcw 4(%rsp)
    addq $8, %rsp
    popq %r15
    popq %r14
    popq %r13
    popq %r12
    popq %rbx
    popq %rbp
    ret
    .size setmpi_switch_stack, .-setmpi_switch_stack

    .globl setmpi_fiber_trampoline
    .type setmpi_fiber_trampoline, @function
setmpi_fiber_trampoline:
    movq %r12, %rdi
    callq *%r13
    ud2
    .size setmpi_fiber_trampoline, .-setmpi_fiber_trampoline
)");

struct Fiber::Context {
    void* callerSp = nullptr;  // the fiber's own is Fiber::savedSp_
};
#else
struct Fiber::Context {
    ucontext_t fiber;
    ucontext_t caller;
};
#endif

namespace {
thread_local Fiber* current = nullptr;

#if SETMPI_FIBER_ASM
// The one stack every fiber of a thread runs on (the assembly switch copies stacks, below).
struct RunStack {
    std::unique_ptr<char[]> memory;
    size_t bytes = 0;
    size_t live = 0;  // fibers started and not finished: their frames hold its addresses
    char* Top() const {
        return reinterpret_cast<char*>(
            (reinterpret_cast<uintptr_t>(memory.get()) + bytes) & ~uintptr_t(15));
    }
};
thread_local RunStack runStack;

// The run stack, at least `bytes` large: a larger one replaces it only while no fiber is live.
RunStack& RunStackFor(size_t bytes) {
    if (bytes > runStack.bytes) {
        if (runStack.live > 0)
            throw std::logic_error("Fiber: a larger stack than the live fibers of this thread run on");
        runStack.memory.reset(new char[bytes]);
        runStack.bytes = bytes;
    }
    return runStack;
}
#endif
}  // namespace

#if SETMPI_FIBER_ASM
// With the assembly switch every fiber of a thread runs on that thread's one run stack: a
// fiber that yields has the part of it in use (its frames, some 2 KB) copied out to a buffer
// of its own, and copied back in before it resumes, to the same addresses, so pointers into
// its frames stay valid whenever it runs. The copies read and write whole consecutive lines,
// while a PU with thousands of fibers on stacks of their own found their frames cold and
// scattered (docs/performance.md, session 6). No fiber may resume another.
Fiber::Fiber(size_t stackBytes) : stackBytes_(stackBytes), ctx_(new Context) {}
Fiber::~Fiber() {
    if (!finished_) --runStack.live;
}
#else
Fiber::Fiber(size_t stackBytes)
    : stack_(new char[stackBytes]), stackBytes_(stackBytes), ctx_(new Context) {}
Fiber::~Fiber() = default;
#endif

Fiber* Fiber::Current() { return current; }

void Fiber::Entry(Fiber* self) {
    try {
        self->body_();
    } catch (...) {
        self->error_ = std::current_exception();
    }
    self->finished_ = true;
#if SETMPI_FIBER_ASM
    --runStack.live;
#endif
    self->body_ = nullptr;
    Yield();  // never resumed again until Start gives it a new stack frame
}

void Fiber::Start(std::function<void()> body) {
    if (!finished_) throw std::logic_error("Fiber::Start on a fiber still running");
#if SETMPI_FIBER_ASM
    // The top of the run stack, 16-byte aligned, with room for the frame switch_stack pops:
    // control words, r15, r14, r13, r12, rbx, rbp, return address (8 words). The frame is
    // written to the fiber's own buffer; Resume copies it to the run stack.
    char* const top = RunStackFor(stackBytes_).Top();
    SaveRoom(16 + 8 * 8);
    ++runStack.live;
#endif
    body_ = std::move(body);
    error_ = nullptr;
    finished_ = false;
#if SETMPI_FIBER_ASM
    uint64_t* sp = reinterpret_cast<uint64_t*>(saved_.get());
    uint32_t control[2];
    asm volatile("stmxcsr %0" : "=m"(control[0]));
    asm volatile("fnstcw %0" : "=m"(control[1]));
    std::memcpy(&sp[0], control, 8);
    sp[1] = 0;                                                  // r15
    sp[2] = 0;                                                  // r14
    sp[3] = reinterpret_cast<uint64_t>(&Fiber::Entry);          // r13
    sp[4] = reinterpret_cast<uint64_t>(this);                   // r12
    sp[5] = 0;                                                  // rbx
    sp[6] = 0;                                                  // rbp
    sp[7] = reinterpret_cast<uint64_t>(&setmpi_fiber_trampoline);  // return address
    sp[8] = sp[9] = 0;
    savedBytes_ = 16 + 8 * 8;
    savedSp_ = top - savedBytes_;
#else
    getcontext(&ctx_->fiber);
    ctx_->fiber.uc_stack.ss_sp = stack_.get();
    ctx_->fiber.uc_stack.ss_size = stackBytes_;
    ctx_->fiber.uc_link = nullptr;
    // makecontext passes int arguments only: the pointer in two halves.
    void (*entry)(unsigned, unsigned) = [](unsigned hi, unsigned lo) {
        Fiber::Entry(reinterpret_cast<Fiber*>((uintptr_t(hi) << 32) | uintptr_t(lo)));
    };
    const uintptr_t p = reinterpret_cast<uintptr_t>(this);
    makecontext(&ctx_->fiber, reinterpret_cast<void (*)()>(entry), 2, unsigned(p >> 32),
                unsigned(p & 0xffffffffu));
#endif
}

#if SETMPI_FIBER_ASM
void Fiber::SaveRoom(size_t bytes) {
    if (bytes <= savedCapacity_) return;
    savedCapacity_ = std::max(bytes, 2 * savedCapacity_);
    saved_.reset(new char[savedCapacity_]);
}
#endif

void Fiber::Resume() {
    Fiber* previous = current;
#if SETMPI_FIBER_ASM
    if (previous) throw std::logic_error("Fiber::Resume from inside a fiber");
    if (finished_) throw std::logic_error("Fiber::Resume on a finished fiber");
    current = this;
    char* const top = runStack.Top();
    std::memcpy(savedSp_, saved_.get(), savedBytes_);
    setmpi_switch_stack(&ctx_->callerSp, savedSp_);
    if (!finished_) {
        // It yielded: keep its frames, from the stack pointer it saved to the top.
        savedBytes_ = size_t(top - static_cast<char*>(savedSp_));
        SaveRoom(savedBytes_);
        std::memcpy(saved_.get(), savedSp_, savedBytes_);
    }
#else
    current = this;
    swapcontext(&ctx_->caller, &ctx_->fiber);
#endif
    current = previous;
    if (error_) {
        std::exception_ptr e = error_;
        error_ = nullptr;
        std::rethrow_exception(e);
    }
}

void Fiber::Prefetch(size_t bytes) const {
#if SETMPI_FIBER_ASM
    // The saved frames, which Resume copies in.
    if (finished_ || !saved_) return;
    const char* p = saved_.get();
    const char* end = p + std::min(bytes, savedBytes_);
    for (; p < end; p += 64) __builtin_prefetch(p, 0, 3);
#else
    (void)bytes;
#endif
}

void Fiber::Yield() {
    Fiber* self = current;
    if (!self) throw std::logic_error("Fiber::Yield outside a fiber");
#if SETMPI_FIBER_ASM
    setmpi_switch_stack(&self->savedSp_, self->ctx_->callerSp);
#else
    swapcontext(&self->ctx_->fiber, &self->ctx_->caller);
#endif
}

}  // namespace setmpi
