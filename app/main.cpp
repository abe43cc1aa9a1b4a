// Temporary entry point while the library is being built; replaced by the CLI.
int main() { return 0; }
