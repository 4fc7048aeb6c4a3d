// Compile cost: including every module and calling nothing.
#include <ctrlkit/ctrlkit.hpp>

int main() { return 0; }
