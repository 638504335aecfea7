# Window means of param_study CSVs (time-weighted by equal 0.5 ms rows): one line per run.
import sys, csv
def means(f, t0, t1):
    rows = list(csv.reader(open(f)))
    h = rows[0]; acc = [0.0]*len(h); n = 0
    for r in rows[1:]:
        t = float(r[0])
        if t0 < t <= t1:
            for i in range(1, len(h)): acc[i] += float(r[i])
            n += 1
    return {h[i]: acc[i]/n for i in range(1, len(h))}
t0, t1 = float(sys.argv[1]), float(sys.argv[2])
cols = None
for f in sys.argv[3:]:
    m = means(f, t0, t1)
    if cols is None:
        cols = list(m.keys())
        print("run," + ",".join(cols))
    print(f.replace(".csv", "") + "," + ",".join(f"{m[c]:.6g}" for c in cols))
