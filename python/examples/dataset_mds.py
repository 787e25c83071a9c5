"""A dataset's MDS embedding as a picture: one point per item, coloured by class.

    PYTHONPATH=build/python /usr/bin/python3 python/examples/dataset_mds.py DATASET_DIR [-o out.png]

DATASET_DIR is a folder written by `landscape dataset` (docs/dataset_format.md). The
coordinates are those `landscape embed` writes to embedding.csv (classical MDS of the
signature distances); the title gives the share of the distance structure the two axes show
and the paper's external/internal distance ratio.
"""

import argparse
import os

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt  # noqa: E402

import interaction_landscapes as il  # noqa: E402


def plot(dataset_dir, output, weights=None):
    ds = il.Dataset(dataset_dir)
    embedding = ds.embedding(dims=2, weights=weights)
    ratio = ds.class_ratios(weights=weights)["all"]["ratio"]
    xy = embedding.coordinates

    fig, ax = plt.subplots(figsize=(6.4, 5.2), dpi=120)
    for label in sorted(set(ds.labels)):
        rows = [i for i, l in enumerate(ds.labels) if l == label]
        ax.scatter(xy[rows, 0], xy[rows, 1], s=48, label=label or "(unlabelled)")
    for i, item in enumerate(ds.items):
        ax.annotate(item.split("_", 1)[-1], xy[i], fontsize=6, alpha=0.6,
                    xytext=(3, 3), textcoords="offset points")
    ax.set_title(f"{os.path.basename(os.path.normpath(dataset_dir))}: MDS of {len(ds)} signatures\n"
                 f"axes show {100 * embedding.explained:.1f} % of the eigenvalue mass, "
                 f"external/internal ratio {ratio:.2f}", fontsize=9)
    ax.set_xlabel("MDS axis 1")
    ax.set_ylabel("MDS axis 2")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(output)
    plt.close(fig)
    return output


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dataset", help="dataset folder written by `landscape dataset`")
    parser.add_argument("-o", "--output", default="mds.png", help="image file (default mds.png)")
    args = parser.parse_args()
    try:
        print("wrote", plot(args.dataset, args.output))
    except il.Error as e:  # one line, as the CLI prints it
        raise SystemExit(f"dataset_mds: error: {e}")


if __name__ == "__main__":
    main()
