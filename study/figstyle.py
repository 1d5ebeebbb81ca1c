"""One style for every figure of the study: column width, mathtext symbols, PDF and PNG.

Figures carry no titles (their captions are in the Markdown beside them). `figure(rows,
height)` makes a figure one IEEE column wide (3.5 in) with `rows` panels sharing the time
axis; `save(fig, path)` writes `path.pdf` and `path.png` (300 dpi), each to a temporary
file renamed into place.
"""

from pathlib import Path

#: One column of a two-column paper [in].
COLUMN = 3.5
#: Two columns [in].
PAGE = 7.16

RC = {
    "font.family": "serif",
    "font.size": 8,
    "axes.labelsize": 8,
    "axes.titlesize": 8,
    "legend.fontsize": 7,
    "xtick.labelsize": 7,
    "ytick.labelsize": 7,
    "mathtext.fontset": "cm",
    "lines.linewidth": 0.8,
    "axes.linewidth": 0.5,
    "grid.linewidth": 0.4,
    "grid.alpha": 0.35,
    "axes.grid": True,
    "legend.frameon": False,
    "legend.handlelength": 1.8,
    "savefig.dpi": 300,
    "savefig.bbox": "tight",
    "savefig.pad_inches": 0.02,
    "pdf.fonttype": 42,
}

#: The same colour for the same thing in every figure.
COLORS = {"isc": "#d62728", "hss": "#1f77b4", "opt": "#2ca02c", "ref": "0.2", "fb": "#1f77b4", "ff": "#d62728",
          "wind": "#2ca02c"}


def use():
    import matplotlib

    matplotlib.use("Agg")
    matplotlib.rcParams.update(RC)


def figure(rows=1, height=2.2, width=COLUMN, sharex=True, ratios=None):
    """A figure of `rows` panels, `height` inches each, one column wide."""
    import matplotlib.pyplot as plt

    use()
    kw = {"gridspec_kw": {"height_ratios": ratios}} if ratios else {}
    fig, axes = plt.subplots(rows, 1, figsize=(width, height * rows if not ratios else height),
                             sharex=sharex, squeeze=False, **kw)
    return fig, [a[0] for a in axes]


def save(fig, path):
    """`path` without or with a suffix: writes <stem>.pdf and <stem>.png beside it; returns the PNG."""
    import matplotlib.pyplot as plt

    path = Path(path).with_suffix("")
    fig.align_ylabels()
    for ext in ("pdf", "png"):
        final = path.with_suffix(f".{ext}")
        tmp = final.with_name(f".{final.stem}.tmp.{ext}")
        # No creation date in the PDF: the same figure gives the same file.
        fig.savefig(tmp, format=ext, metadata={"CreationDate": None} if ext == "pdf" else {})
        tmp.replace(final)
    plt.close(fig)
    return path.with_suffix(".png")
