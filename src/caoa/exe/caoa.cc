#include "caoa/exe/commands.h"

int main(int argc, char** argv) { return caoa::RunCommandLine(argc, argv); }
