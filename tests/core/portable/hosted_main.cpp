// The portable core tests as an ordinary process (host, armhf and arm64 under qemu-user).
#include <cstdio>

#include "kr_test.hpp"

void kr::test::write_text(const char* text) { std::fputs(text, stdout); }

int main() { return kr::test::run_all() == 0 ? 0 : 1; }
