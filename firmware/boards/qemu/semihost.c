#include "semihost.h"

static uint32_t semihost_call(uint32_t op, const void *arg)
{
    register uint32_t r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

void semihost_write0(const char *text) { (void)semihost_call(0x04u, text); }

void semihost_exit(uint32_t status)
{
    static const uint32_t application_exit = 0x20026u;
    uint32_t block[2] = {application_exit, status};
    (void)semihost_call(0x20u, block);
    for (;;) {
    }
}
