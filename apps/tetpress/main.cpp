// The tetpress command line (placeholder until the info command lands).
int main() { return 0; }
