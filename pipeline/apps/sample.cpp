// The `sample` stage executable; `sample --help` says what it reads and writes.
#include "pipeline/stage_cli.h"

int main(int argc, char** argv) {
  return chuteflow::pipeline::stage_main("sample", argc, argv);
}
