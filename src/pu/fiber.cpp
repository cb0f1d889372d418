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
}

Fiber::Fiber(size_t stackBytes)
    : stack_(new char[stackBytes]), stackBytes_(stackBytes), ctx_(new Context) {}

Fiber::~Fiber() = default;

Fiber* Fiber::Current() { return current; }

void Fiber::Entry(Fiber* self) {
    try {
        self->body_();
    } catch (...) {
        self->error_ = std::current_exception();
    }
    self->finished_ = true;
    self->body_ = nullptr;
    Yield();  // never resumed again until Start gives it a new stack frame
}

void Fiber::Start(std::function<void()> body) {
    if (!finished_) throw std::logic_error("Fiber::Start on a fiber still running");
    body_ = std::move(body);
    error_ = nullptr;
    finished_ = false;
#if SETMPI_FIBER_ASM
    // The top of the stack, 16-byte aligned, with room for the frame switch_stack pops:
    // control words, r15, r14, r13, r12, rbx, rbp, return address (8 words).
    uintptr_t top = (reinterpret_cast<uintptr_t>(stack_.get()) + stackBytes_) & ~uintptr_t(15);
    uint64_t* sp = reinterpret_cast<uint64_t*>(top - 16 - 8 * 8);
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
    savedSp_ = sp;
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

void Fiber::Resume() {
    Fiber* previous = current;
    current = this;
#if SETMPI_FIBER_ASM
    setmpi_switch_stack(&ctx_->callerSp, savedSp_);
#else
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
    if (finished_ || savedSp_ == nullptr) return;
    const char* sp = static_cast<const char*>(savedSp_);
    const char* end = std::min<const char*>(stack_.get() + stackBytes_, sp + bytes);
    for (const char* p = sp; p < end; p += 64) __builtin_prefetch(p, 1, 3);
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
