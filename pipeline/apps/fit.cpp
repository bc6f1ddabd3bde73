// The `fit` stage executable; `fit --help` says what it reads and writes.
#include "pipeline/stage_cli.h"

int main(int argc, char** argv) {
  return chuteflow::pipeline::stage_main("fit", argc, argv);
}
