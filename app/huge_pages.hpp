#pragma once
// Maps of millions of points are arrays of hundreds of MB; faulting them in
// 4 KiB pages costs more than reading the file (a 4.2 M-point stage map:
// 2.4 s to read with 4 KiB pages, 0.2–1.6 s with transparent huge pages, on
// this project's 2-core VM). glibc's malloc asks for huge pages only when the
// tunable glibc.malloc.hugetlb=1 is set at start-up, so the executable
// re-executes itself once with it (FORESTINV_HUGE_PAGES=0 turns this off).

namespace forestinv::app {

// Returns normally when nothing needs doing or the re-exec is not possible;
// does not return when it re-executes.
void ReexecWithHugePages(int argc, char** argv);

}  // namespace forestinv::app
