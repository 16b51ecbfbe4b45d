# Known false positives of tools/static_checks.sh, one per line:
#   tool|check|file|a substring of the flagged source line|why it is a false positive
# A finding is dropped only when tool, check, file and the line's text all match, so a real
# finding on another line (or after the line changes) still fails the checks.
cppcheck|uninitvar|src/offline/irl.c|irl->psi[f] = psi[f]|psi[0..n_feat-1] is written by the loop above over the same range (cppcheck assumes that loop runs zero times but this one more)
cppcheck|uninitvar|src/offline/sim.c|kj[jm].since_onset_s|kj[0..nj-1] is filled above; jm < nj because n_ch > 4 only for the two-joint motion
clang-tidy|clang-analyzer-core.uninitialized.Assign|src/offline/sim.c|kj[jm].since_onset_s|as the cppcheck entry above
clang-tidy|clang-analyzer-core.uninitialized.Assign|src/filter_design.c|sos[0] *= k|the loop above writes every section (np_ == nz == 0 on this path means all poles were paired into sections)
clang-tidy|clang-analyzer-core.NonNullParamChecker|src/io/io_writer.c|strrchr(w->dst_path, '/')|dst_path is NULL only for stdout writers, which returned above
clang-tidy|clang-analyzer-core.DivideZero|src/wavelet.c|ptrdiff_t q = a / b|fdiv is documented and only called with b > 0 (the filter length or 2)
clang-tidy|clang-analyzer-core.uninitialized.Assign|src/dynamics.c|z[i] = zz[i]|zz[0..k-1] is written by the channel loop above: k advances by exactly the n_feat values each channel stores
clang-tidy|performance-no-int-to-ptr|src/dynamics.c|(void *)(uintptr_t)m|deliberate: drops const for the callback's void *user without -Wcast-qual noise; f never writes through it
clang-tidy|clang-analyzer-unix.Malloc|src/io/io_reader.c|d[n] = '\0';|malloc(n + 1) is never a zero-size allocation (the analyzer assumes n == SIZE_MAX, impossible for a length of bytes in memory)
