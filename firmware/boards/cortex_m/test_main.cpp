// The portable core tests as a bare-metal image: output and exit status over semihosting.
#include "kr/firmware/boards/cortex_m/semihosting.hpp"
#include "kr_test.hpp"

void kr::test::write_text(const char* text) { kr::baremetal::semihost_write(text); }

int main() { return kr::test::run_all() == 0 ? 0 : 1; }
