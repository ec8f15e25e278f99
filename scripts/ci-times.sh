#!/usr/bin/env bash
# Where a `make test` (or `.ci/run`) log's time went: the wall time of each step, from the
# "ci-stage NAME SECONDS" lines the Makefile prints as each step begins, then for each CTest run
# its tests' summed time, its wall time, each label's time (one label per layer; <layer>-learns
# for the learning-threshold runs) and its longest tests, the browser test's own time and the
# fuzz runs'.
#   .ci/run 2>&1 | tee ci.log; scripts/ci-times.sh ci.log [N]     (N longest tests, default 8)
# A log without ci-stage lines (older commits) still gives the CTest part.
set -euo pipefail
log=${1:?usage: scripts/ci-times.sh LOG [N]}
top=${2:-8}
[ -r "$log" ] || { echo "ci-times: cannot read $log" >&2; exit 1; }
awk -v top="$top" '
  function flush_ctest(   i, j, k, t, n) {
    if (!in_ctest) return
    report = report sprintf("\nctest during %s: %d tests, %.1f s summed, %s s wall\n", ctest_stage,
                            ntests, sum, real)
    for (i = 1; i <= nlabels; i++) report = report "  " labels[i] "\n"
    n = ntests < top ? ntests : top
    for (i = 1; i <= n; i++) {       # selection of the n longest
      k = 0
      for (j = 1; j <= ntests; j++) if (!(j in used) && (k == 0 || secs[j] > secs[k])) k = j
      used[k] = 1
      report = report sprintf("  %8.2f s  %s\n", secs[k], names[k])
    }
    in_ctest = 0; ntests = 0; sum = 0; nlabels = 0; real = "?"; in_labels = 0
    delete secs; delete names; delete used; delete labels
  }
  /^ci-stage / {
    stage[++nst] = $2; at[nst] = $3 + 0
    if (in_ctest && real != "?") flush_ctest()
    current = $2; next
  }
  /^Test project / { flush_ctest(); in_ctest = 1; ctest_stage = current == "" ? "?" : current; real = "?" }
  in_ctest && / Test +#[0-9]+: / {
    for (i = 1; i <= NF; i++) if ($i == "sec") { t = $(i - 1) }
    for (i = 1; i <= NF; i++) if ($i ~ /^#[0-9]+:$/) { name = $(i + 1) }
    secs[++ntests] = t + 0; names[ntests] = name; sum += t; next
  }
  /^(PASS|FAILED): browser test, / { sub(/; screenshots in .*/, ""); web = $0; next }
  /^fuzz: .* inputs in / { fuzz = fuzz "  " $0 "\n"; next }
  in_ctest && /^Label Time Summary:/ { in_labels = 1; next }
  in_ctest && in_labels && /sec\*proc/ { labels[++nlabels] = $0; next }
  in_ctest && /^Total Test time \(real\)/ { real = $(NF - 1); in_labels = 0 }
  END {
    if (nst > 0) {
      printf "%-16s %9s %7s\n", "step", "seconds", "min"
      for (i = 1; i < nst; i++)
        printf "%-16s %9.1f %7.2f\n", stage[i], at[i + 1] - at[i], (at[i + 1] - at[i]) / 60
      if (stage[nst] != "end") printf "%-16s %9s (no end line: the log stops inside this step)\n", stage[nst], "?"
      printf "%-16s %9.1f %7.2f\n", "total", at[nst] - at[1], (at[nst] - at[1]) / 60
    } else {
      print "ci-times: no ci-stage lines (a log from before they were printed): CTest runs only"
    }
    flush_ctest()
    printf "%s", report
    if (web != "") printf "\nthe browser test (its own clock, npm ci excluded):\n  %s\n", web
    if (fuzz != "") printf "\nthe fuzz runs:\n%s", fuzz
  }
' "$log"
