"""Reference eigenvalues for tests/numerics_vs_crates.rs (eigen_accuracy_vs_mpmath).

Reads the state matrices that tests/numerics_vs_crates.rs writes (up to 40 x 40), computes
their eigenvalues with mpmath at 40 digits from the exact binary value of every entry, and
prints each matrix with its eigenvalues (20 digits):
  AEROFIN_NUMERICS_MATRICES=/tmp/matrices.txt \\
    cargo test --release --test numerics_vs_crates eigen_solver_vs_faer_alone
  python3 tests/numerics/eigen_reference.py /tmp/matrices.txt > tests/numerics/eigen_reference.txt
"""
import sys

import mpmath

mpmath.mp.dps = 40
lines = open(sys.argv[1]).read().splitlines()
print("# mpmath %s eig at 40 digits; per matrix: header, n rows, n eigenvalues (re im)" % mpmath.__version__)
i = 0
while i < len(lines):
    tag, seed, corrected, n = lines[i].split()
    n = int(n)
    rows = [[float(v) for v in lines[i + 1 + r].split()] for r in range(n)]
    i += 1 + n
    values = mpmath.eig(mpmath.matrix(rows), left=False, right=False)
    print("matrix %s %s %d" % (seed, corrected, n))
    for row in rows:
        print(" ".join(repr(v) for v in row))
    for v in values:
        v = mpmath.mpc(v)
        print("%s %s" % (mpmath.nstr(v.real, 20, min_fixed=1, max_fixed=0),
                         mpmath.nstr(v.imag, 20, min_fixed=1, max_fixed=0)))
    sys.stdout.flush()
