#include <iostream>
int main() { std::cerr << "adam: CLI under construction\n"; return 2; }
