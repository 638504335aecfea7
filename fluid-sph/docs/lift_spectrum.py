# Lift spectrum and drag mean of a wake_kick CSV: python3 lift_spectrum.py OUT.csv T_START T_END
import numpy as np, sys
d = np.genfromtxt(sys.argv[1], delimiter=',', names=True, invalid_raise=False)
t, D, L = d['t'], d['drag'], d['lift']
a, b = float(sys.argv[2]), float(sys.argv[3])
m = (t >= a) & (t < b)
l = L[m] - L[m].mean()
f = np.fft.rfftfreq(len(l), 5e-4); A = 2*np.abs(np.fft.rfft(l))/len(l)
out = []
for lo, hi in [(3,6),(6,15),(15,30),(50,100)]:
    bb=(f>=lo)&(f<hi); k=np.argmax(A*bb)
    out.append(f"{lo}-{hi} Hz max {A[k]:.1f} N at {f[k]:.2f} Hz")
print(f"{sys.argv[1]} {a}-{min(b,t[-1]):.2f} s: drag mean {D[m].mean():.1f} N, lift mean {L[m].mean():.1f} N; " + "; ".join(out))
