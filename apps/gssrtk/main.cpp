// gssrtk command-line entry point (subcommands are being added in this session).
#include <cstdio>
int main(int argc, char**) {
  std::fprintf(stderr, "usage: gssrtk <solve|convert|eval|plot|simulate|demo> [options]\n");
  return argc > 1 ? 2 : 2;
}
