#!/usr/bin/python3
"""Reference cross spectral densities for tests/dsp/welch_test.cc, from scipy.signal.csd.

Regenerate (numpy + scipy, e.g. Debian's python3-scipy) from the repository root with

    /usr/bin/python3 tests/dsp/reference/welch_reference.py > tests/dsp/reference/welch_reference.txt

The signal is built from integer arithmetic and one IEEE division and addition per sample, so
the C++ test rebuilds it bit for bit (see TestSignal in welch_test.cc):

    x_a(n) = ((7919 (a + 1) n + 13 a^2 + 5) mod 1009) / 1009 - 0.5 + 0.75 (a + 1),
    n = 0 .. 95, a = 0, 1.

The offsets 0.75 (a + 1) make the per-segment mean removal matter. For each case the output
lists, per one-sided bin j, the frequency and the upper triangle S_00 S_01 S_11
of the spectral matrix (real, imaginary) with S_ab = csd(x_a, x_b) = mean(conj(X_a) X_b) scaled
to a density, scipy's convention and vibiso's.
"""
import numpy as np
import scipy
import scipy.signal

N = 96
CHANNELS = 2
FS = 250.0
# (vibiso window name, scipy window name, nperseg, noverlap, detrend)
CASES = [
    ("hann", "hann", 16, 8, "constant"),
    ("rectangular", "boxcar", 15, 5, False),
    ("hamming", "hamming", 24, 18, "constant"),
    ("blackman-harris", "blackmanharris", 32, 16, False),
]


def signal():
    x = np.empty((N, CHANNELS))
    for a in range(CHANNELS):
        for n in range(N):
            k = (7919 * (a + 1) * n + 13 * a * a + 5) % 1009
            x[n, a] = k / 1009.0 - 0.5 + 0.75 * (a + 1)
    return x


def main():
    x = signal()
    print(f"# scipy {scipy.__version__}, numpy {np.__version__}; N {N}, fs {FS}")
    print("# case <window> <nperseg> <noverlap> <remove_mean 0|1>; then per bin:")
    print("# j f re(S00) im(S00) re(S01) im(S01) re(S11) im(S11) (upper triangle, row-major)")
    for name, scipy_name, nperseg, noverlap, detrend in CASES:
        print(f"case {name} {nperseg} {noverlap} {0 if detrend is False else 1}")
        spectra = {}
        for a in range(CHANNELS):
            for b in range(a, CHANNELS):
                f, s = scipy.signal.csd(x[:, a], x[:, b], fs=FS, window=scipy_name,
                                        nperseg=nperseg, noverlap=noverlap, detrend=detrend,
                                        scaling="density", return_onesided=True)
                spectra[(a, b)] = s
        for j in range(len(f)):
            fields = [str(j), repr(float(f[j]))]
            for a in range(CHANNELS):
                for b in range(a, CHANNELS):
                    z = spectra[(a, b)][j]
                    fields += [f"{z.real:.17g}", f"{z.imag:.17g}"]
            print(" ".join(fields))


if __name__ == "__main__":
    main()
