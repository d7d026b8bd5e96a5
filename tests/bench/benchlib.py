"""What the benchmark scripts of tests/bench share: the Student t point of the 95 % CIs they
print, the atomic write of their outputs (a table, JSON or CSV is complete or absent), and the
opening of an HDF5 input with the toolkit's error form."""
import contextlib, os, tempfile


def t975(df):
    """Student t 97.5 % point with df degrees of freedom (scipy when present)."""
    try:
        from scipy.stats import t
        return float(t.ppf(0.975, df))
    except ImportError:  # Student t 97.5 % points, df 1..10 (then the normal 1.96 is within 12 %)
        tab = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228]
        return tab[df - 1] if df <= len(tab) else 1.96 + 2.4 / df


def atomic_write(path, text):
    """Writes `text` to `path` through a temporary in the same folder, renamed into place."""
    d = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".bench-", dir=d)
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise


@contextlib.contextmanager
def h5_input(path, prog, what):
    """Opens `path` read-only. An unreadable file ends the script with "prog: path: cannot open
    (...)", a missing dataset with "prog: path: not a `what` (missing ...)"; exit status 1."""
    import h5py
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        raise SystemExit(f"{prog}: {path}: cannot open ({e})")
    with f:
        try:
            yield f
        except KeyError as e:
            raise SystemExit(f"{prog}: {path}: not a {what} (missing {e})")
