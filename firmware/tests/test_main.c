#include <stdio.h>

#include "check.h"

int check_failures;
int check_count;

int main(void)
{
    static const struct {
        const char *name;
        void (*run)(void);
    } suites[] = {
        {"protocol", test_protocol}, {"fuzz", test_fuzz},   {"rhythm", test_rhythm},
        {"supervisor", test_supervisor}, {"tcu", test_tcu}, {"control", test_control},
    };
    for (size_t i = 0; i < sizeof suites / sizeof suites[0]; i++) {
        int before = check_failures;
        suites[i].run();
        printf("%-12s %s\n", suites[i].name, check_failures == before ? "ok" : "FAILED");
    }
    printf("%d checks, %d failed\n", check_count, check_failures);
    return check_failures == 0 ? 0 : 1;
}
