"""A curl-field sweep: the two-link arm (the generic ``reach`` task's default plant) reaches
10 cm forward in 0.5 s in a clockwise curl field F = b [0 1; -1 0] v of gain b = 0, 5, 10,
15 N·s/m, which pushes the hand to the right of its path; the controller does not know the
field, and the peak lateral deviation of the mean hand path rises with the gain.

    python scripts/examples/curl_field_sweep.py [--trials 50] [--csv curl_field_sweep.csv]
"""

import argparse

import mjofc.tasks as tasks

GAINS = [0.0, 5.0, 10.0, 15.0]  # N·s/m


def main(argv=None):
    ap = argparse.ArgumentParser(description="curl-field sweep of the two-link arm's reach, to a CSV")
    ap.add_argument("--trials", type=int, default=50, help="trials per gain (default 50)")
    ap.add_argument("--csv", default="curl_field_sweep.csv", help="the table written (default %(default)s)")
    args = ap.parse_args(argv)
    # one row per gain: the options, the point's seed, every metric and its standard error
    table = tasks.sweep("reach", {"field_gain": GAINS}, trials=args.trials, seed=0,
                        options={"target": (0.0, 0.1), "duration": 0.5, "field": "curl"})
    table.to_csv(args.csv, index=False)
    for _, row in table.iterrows():
        print(f"gain {row.field_gain:4.1f} N·s/m: peak lateral deviation {1e3 * row.hand_lateral_peak_m:+6.2f} "
              f"± {1e3 * row.hand_lateral_peak_m_se:.2f} mm at {row.hand_lateral_peak_time_s:.2f} s, "
              f"end {1e3 * row.hand_lateral_end_m:+6.2f} mm")
    rises = bool(table["hand_lateral_peak_m"].is_monotonic_increasing)
    print(f"the peak lateral deviation rises with the gain: {rises}; table: {args.csv}")
    return table


if __name__ == "__main__":
    main()
