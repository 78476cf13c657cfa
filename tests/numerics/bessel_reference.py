"""Reference values J_n(z) for tests/numerics_vs_crates.rs and benches/numerics.rs.

J_n(z) by mpmath at 30 digits (printed to 20), at the exact binary value of each f64
argument, for every order the Mach box's kernel takes there (0..=order_for_full_precision(z)
of src/aerodynamics/lifting_surface/bessel.rs, z + 14 (z + 1)^(1/3) + 4 rounded up), on 48
arguments from 0.01 to 100.
Run: python3 tests/numerics/bessel_reference.py > tests/numerics/bessel_reference.txt
"""
import math

import mpmath

mpmath.mp.dps = 30
ARGS = [0.01, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0, 1.3, 1.7, 2.0, 2.405, 2.5, 3.0, 3.7,
        4.5, 5.0, 5.52, 6.3, 7.0, 8.0, 8.654, 9.5, 10.0, 11.3, 12.5, 14.0, 15.7, 17.0,
        18.9, 20.0, 22.5, 25.0, 27.3, 30.0, 33.3, 37.0, 40.0, 45.0, 50.0, 55.5, 60.0,
        66.6, 70.0, 77.7, 85.0, 92.5, 100.0]
print("# z n J_n(z) (mpmath %s, 30 digits)" % mpmath.__version__)
for z in ARGS:
    top = math.ceil(z + 14.0 * (z + 1.0) ** (1.0 / 3.0) + 4.0)
    for n in range(top + 1):
        print("%r %d %s" % (z, n, mpmath.nstr(mpmath.besselj(n, mpmath.mpf(z)), 20, min_fixed=1, max_fixed=0)))
