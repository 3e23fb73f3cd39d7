#!/usr/bin/env python3
"""Mutation check of the test suite: does every listed source mutation make a test fail?

Each mutation is (file, exact original text, replacement, description). The
tree is copied once into a work folder (default build-mutation/, reused by the
next run: only files whose content changed are rewritten, so the build there
stays incremental), configured and built once (Release, benchmarks off). Then,
for each mutation: apply it to the copy, rebuild incrementally, run every test
binary with --gtest_brief, record which tests failed, revert. A table
"mutation | caught by" is printed (and written as Markdown with --markdown).

Exit status: 0 if every mutation was caught; 1 if one was not, if a
mutation's original text is missing or not unique in its file (the list is
stale: update it as the code moves), if a mutation does not compile, or if the
unmutated suite fails.

Not part of CI (it takes about an hour on a 2-core machine). Usage:
    nice -n 10 /usr/bin/python3 scripts/mutation_check.py [--work DIR] [--only NAME ...]
        [--markdown FILE] [--jobs N] [--skip-baseline]
"""

import argparse
import concurrent.futures
import os
import re
import subprocess
import sys
import time
from dataclasses import dataclass


@dataclass(frozen=True)
class Mutation:
    name: str
    file: str
    original: str
    replacement: str
    description: str


# Keep this list current: the script fails loudly when an original text is no
# longer found exactly once.
MUTATIONS = [
    Mutation(
        "law20_gamma_d_sign",
        "src/control/tracking_law.cpp",
        "    f.noalias() -= Jpi.transpose() * L.k;",
        "    f.noalias() += Jpi.transpose() * L.k;",
        "law (20): the sign of the Γ_d s term flipped",
    ),
    Mutation(
        "native_c_no_gyroscopic",
        "src/model/native_model.cpp",
        "const Vector6d half_gyro = 0.5 * spatial::cross_force(S, s.composite_momentum);",
        "const Vector6d half_gyro = 0.0 * spatial::cross_force(S, s.composite_momentum);",
        "native model: the gyroscopic (skew) half of C removed (Ṁ = C + Cᵀ still holds)",
    ),
    Mutation(
        "pinv_keeps_sigma_eq_eps",
        "src/math/truncated_pinv.cpp",
        "sigma_(rank_) > cut) ++rank_;",
        "sigma_(rank_) >= cut) ++rank_;",
        "B⁺_ε (SVD): σ = ε retained instead of dropped (> became >=)",
    ),
    Mutation(
        "gram_pinv_keeps_lambda_eq_cut",
        "src/math/truncated_gram_pinv.cpp",
        "lambda_(rank_) > cut) ++rank_;",
        "lambda_(rank_) >= cut) ++rank_;",
        "K⁺ (Gram, the hierarchy's): λ = cut retained instead of dropped (> became >=)",
    ),
    Mutation(
        "pinv_derivative_drops_term",
        "src/math/truncated_pinv.cpp",
        "      W_(j, i) += (sj * g(j, i) + si * g(i, j)) / ((si * si - sj * sj) * si);",
        "      static_cast<void>(sj);",  # sj still read: builds with -Werror too
        "d(B⁺_ε): the v_j u_iᵀ (discarded right singular vectors) term dropped",
    ),
    Mutation(
        "baseline_inverse_derivative_sign",
        "src/baselines/inverse_extended_jacobian.cpp",
        "out.jbar_pinv_dot.noalias() = -out.jbar_pinv * nn_;",
        "out.jbar_pinv_dot.noalias() = out.jbar_pinv * nn_;",
        "[13] baseline: d(J̄⁻¹) = +J̄⁻¹ d(J̄) J̄⁻¹ (sign flipped)",
    ),
    Mutation(
        "gram_factor_no_discarded_correction",
        "src/math/truncated_gram_pinv.cpp",
        "    add_product(T, WD, WK);",
        "",
        "factor path of K⁺: the correction for nonzero discarded eigenvalues set to zero",
    ),
    Mutation(
        "full_rank_inverse_derivative_sign",
        "src/control/hierarchy_kernel.hpp",
        "      Kpd.noalias() = -Kp * KdKp;",
        "      Kpd.noalias() = Kp * KdKp;",
        "hierarchy, nothing discarded: d(K⁻¹) = +K⁻¹ K̇ K⁻¹ (sign flipped)",
    ),
    Mutation(
        "one_dof_pinv_derivative_drops_term",
        "src/control/hierarchy_kernel.hpp",
        "  const VecM Kpd_a = nu / lambda - (2.0 * ab / (lambda * lambda)) * a;",
        "  const VecM Kpd_a = nu / lambda;",
        "hierarchy, one DoF left: the −2(aᵀb) a/λ² term of d(K⁺) a dropped",
    ),
    Mutation(
        "law22_vr_feedforward_uses_v",
        "src/control/tracking_law.cpp",
        "    L.p.noalias() += Jpi * v_r;\n    L.p_dot.noalias() += Jpdi * v_r;",
        "    L.p.noalias() += Jpi * v;\n    L.p_dot.noalias() += Jpdi * v;",
        "law (22): Γ v instead of Γ v_r (the feedforward law turned into a non-decoupled (20))",
    ),
    Mutation(
        "gated_task_drops_jacobian_rate",
        "src/tasks/gated_task.cpp",
        "    jacobian_dot_ = inner_->jacobian_dot();",
        "    jacobian_dot_ = 0.0 * inner_->jacobian_dot();",
        "gated task: J̇ of the inner chart not passed on while the gate is on",
    ),
    Mutation(
        "euler_table_xzy_as_xyz",
        "src/math/euler_angles.cpp",
        "make_chart(0, 1, 2), make_chart(0, 2, 1),",
        "make_chart(0, 1, 2), make_chart(0, 1, 2),",
        "Euler charts: the sequence named XZY given the axes of XYZ",
    ),
    Mutation(
        "simulator_no_velocity_guard",
        "src/sim/simulator.cpp",
        "if (plant.qd().cwiseAbs().maxCoeff() > settings.max_abs_qd)",
        "if (false && plant.qd().cwiseAbs().maxCoeff() > settings.max_abs_qd)",
        "simulator: the velocity bound of the divergence guard ignored",
    ),
    # the baselines' defining terms (tests/test_baselines.cpp)
    Mutation(
        "damped_hierarchy_no_projection",
        "src/baselines/damped_hierarchy.cpp",
        "Jb.noalias() = J.middleRows(o, mi) * P_;  // (5)",
        "Jb = J.middleRows(o, mi);  // (5)",
        "damped hierarchy: J̄_i = J_i, the null space of the tasks above not applied (5)",
    ),
    Mutation(
        "damped_filter_undamped",
        "src/math/damped_gram_inverse.cpp",
        "return 1.0 / (mu + l2 * (1.0 - mu / e2));",
        "return 1.0 / (mu + 0.0 * l2);",  # l2 still read: builds with -Werror too
        "damped inverse: no damping inside the band (1/μ)",
    ),
    Mutation(
        "damped_hierarchy_inverse_derivative_term",
        "src/baselines/damped_hierarchy.cpp",
        "Jp_dot.noalias() += JW.transpose() * G_dot;",
        "Jp_dot.noalias() += 0.0 * (JW.transpose() * G_dot);",
        "damped hierarchy: the M⁻¹ J̄ᵀ d(K^#) term of d(J̄^#) dropped",
    ),
    Mutation(
        "nullspace_law_ignores_higher_accelerations",
        "src/baselines/nullspace_projection_law.cpp",
        "r.noalias() -= in.J->middleRows(o, mi) * qdd_;",
        "r.noalias() -= 0.0 * (in.J->middleRows(o, mi) * qdd_);",
        "null-space projection law: the − J_i q̈_{i−1} term dropped",
    ),
    Mutation(
        "weighted_law_ignores_weights",
        "src/baselines/weighted_tasks_law.cpp",
        "H_.noalias() += weights_[i] * Ji.transpose() * Ji;",
        "H_.noalias() += Ji.transpose() * Ji;",
        "soft priorities: the weights left out of the normal matrix",
    ),
    Mutation(
        "acceleration_targets_no_damping_pole",
        "src/baselines/task_acceleration_targets.cpp",
        "a_ -= c_.cwiseProduct(*out.s);",
        "a_ -= 0.0 * c_.cwiseProduct(*out.s);",
        "acceleration-level baselines: the − c s term of the task acceleration dropped",
    ),
    Mutation(
        "spent_task_keeps_roundoff_rank",
        "src/control/hierarchy_kernel.hpp",
        "  if (spent_now) rank = 0;",
        "  if (false) rank = 0;",
        "hierarchy: a task with tr K_i < ε² keeps an eigenvalue computed a few ulps above the cut",
    ),
    Mutation(
        "native_axis_sign_dropped",
        "src/model/native_model.cpp",
        "s = u(a) * std::sin(q);",
        "s = std::sin(q);",
        "native model: a joint about −e_a turned as if about +e_a",
    ),
    Mutation(
        "rank_one_law_drops_h_dot",
        "src/control/tracking_law.cpp",
        "L.p_dot += hx * g_dot + hx_dot * g;",
        "L.p_dot += hx * g_dot + 0.0 * hx_dot * g;",
        "law: a rank-one task's d(J̄_i⁺) x without its g ḣᵀ x term",
    ),
    Mutation(
        "rank_one_law20_gamma_d_sign",
        "src/control/tracking_law.cpp",
        "f = -g.dot(L.k) * h;",
        "f = g.dot(L.k) * h;",
        "law (20), a rank-one task: the sign of its Γ_d s term flipped",
    ),
    Mutation(
        "rank_one_law_hands_on_g_for_g_dot",
        "src/control/tracking_law.cpp",
        "  L.u2 += hw * g_dot;",
        "  L.u2 += hw * g;",
        "law, a rank-one task: d(J̄_i⁺) w_i handed to the tasks below with g for ġ",
    ),
    Mutation(
        "rank_one_factor_disagrees",
        "src/control/hierarchy_kernel.hpp",
        "factor(2) = Kpd_a;",
        "factor(2) = 0.5 * Kpd_a;",
        "hierarchy: a rank-one task's ḣ no longer that of its d(J̄_i⁺) block",
    ),
]

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def log(msg):
    print(msg, flush=True)


def tree_files(root):
    """Tracked and untracked-but-not-ignored files of the source tree."""
    out = subprocess.run(
        ["git", "-C", root, "ls-files", "--cached", "--others", "--exclude-standard", "-z"],
        check=True, capture_output=True).stdout.decode()
    return sorted(f for f in out.split("\0") if f and os.path.isfile(os.path.join(root, f)))


def sync_tree(src, dst):
    """Copies src's files into dst, rewriting only the ones whose content differs."""
    wanted = set(tree_files(src))
    changed = 0
    for rel in wanted:
        a, b = os.path.join(src, rel), os.path.join(dst, rel)
        with open(a, "rb") as f:
            data = f.read()
        if os.path.isfile(b):
            with open(b, "rb") as f:
                if f.read() == data:
                    continue
        os.makedirs(os.path.dirname(b), exist_ok=True)
        with open(b, "wb") as f:
            f.write(data)
        os.chmod(b, os.stat(a).st_mode)
        changed += 1
    # files removed from the source tree (e.g. a deleted test) leave the copy too
    for sub in ("src", "include", "tests", "apps", "scenarios", "robots", "cmake"):
        for dirpath, _, names in os.walk(os.path.join(dst, sub)):
            for name in names:
                rel = os.path.relpath(os.path.join(dirpath, name), dst)
                if rel not in wanted:
                    os.remove(os.path.join(dirpath, name))
                    changed += 1
    return changed


def run(cmd, **kw):
    return subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kw)


TARGETS = None  # None: everything; else the test binaries of --tests


def build(tree, build_dir, jobs):
    cmd = ["cmake", "--build", build_dir, "-j", str(jobs)]
    if TARGETS:
        cmd += ["--target"] + TARGETS
    r = run(cmd)
    if r.returncode != 0:
        tail = "\n".join(r.stdout.splitlines()[-30:])
        return False, tail
    return True, ""


def test_binaries(build_dir):
    d = os.path.join(build_dir, "tests")
    return sorted(os.path.join(d, f) for f in os.listdir(d)
                  if f.startswith("test_") and (not TARGETS or f in TARGETS) and os.access(os.path.join(d, f), os.X_OK)
                  and os.path.isfile(os.path.join(d, f)))


FAILED = re.compile(r"^\[  FAILED  \] (\S+)", re.M)


def run_binary(path, timeout):
    name = os.path.basename(path)
    try:
        r = run([path, "--gtest_brief=1"], timeout=timeout, cwd=os.path.dirname(path))
    except subprocess.TimeoutExpired:
        return name, ["%s (timeout)" % name]
    # parameterised tests are reported as "Name, where GetParam() = ..."
    failed = sorted(set(f.rstrip(",") for f in FAILED.findall(r.stdout)))
    if r.returncode != 0 and not failed:
        failed = ["%s (exit %d)" % (name, r.returncode)]
    return name, failed


def run_suite(build_dir, jobs, timeout):
    failures = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        for _, failed in pool.map(lambda p: run_binary(p, timeout), test_binaries(build_dir)):
            failures += failed
    return sorted(failures)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--work", default=os.path.join(ROOT, "build-mutation"),
                    help="work folder (copy of the tree and its build), reused between runs")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--only", nargs="*", help="names of the mutations to run (default: all)")
    ap.add_argument("--markdown", help="also write the table as Markdown to this file")
    ap.add_argument("--skip-baseline", action="store_true",
                    help="do not run the unmutated suite first")
    ap.add_argument("--in-place", metavar="BUILD_DIR",
                    help="mutate this source tree itself and rebuild BUILD_DIR, an existing build "
                         "of it (no copy, no first build; every file is restored after its "
                         "mutation, also on error or Ctrl-C). Only for a tree nobody else is "
                         "editing meanwhile")
    ap.add_argument("--tests", nargs="*",
                    help="build and run only these test binaries (a quicker, partial table: "
                         "'caught by' then lists only tests among them)")
    ap.add_argument("--build-only", action="store_true",
                    help="only sync and build the work copy (to prepare a later run)")
    ap.add_argument("--timeout", type=float, default=1200.0, help="per test binary, seconds")
    args = ap.parse_args()
    global TARGETS
    TARGETS = args.tests or None

    mutations = [m for m in MUTATIONS if not args.only or m.name in args.only]
    if args.only and len(mutations) != len(args.only):
        sys.exit("unknown mutation in --only: %s" % sorted(set(args.only) - {m.name for m in MUTATIONS}))

    # The list is current: every original text occurs exactly once in the source tree.
    stale = []
    for m in mutations:
        with open(os.path.join(ROOT, m.file), encoding="utf-8") as f:
            count = f.read().count(m.original)
        if count != 1:
            stale.append("%s: original text found %d times in %s:\n    %r" %
                         (m.name, count, m.file, m.original))
    if stale:
        log("STALE MUTATION LIST (update scripts/mutation_check.py):\n" + "\n".join(stale))
        return 1

    start = time.time()
    if args.in_place:
        tree, build_dir = ROOT, os.path.abspath(args.in_place)
    else:
        tree = os.path.join(args.work, "tree")
        build_dir = os.path.join(args.work, "build")
        os.makedirs(tree, exist_ok=True)
        log("syncing %s -> %s: %d files rewritten" % (ROOT, tree, sync_tree(ROOT, tree)))
        # the replay viewer's npm packages are not tracked: the copy uses the
        # tree's, so that it builds the viewer (and its tests pass) as the tree does
        modules = os.path.join(ROOT, "web", "node_modules")
        if os.path.isdir(modules) and not os.path.exists(os.path.join(tree, "web", "node_modules")):
            os.symlink(modules, os.path.join(tree, "web", "node_modules"))
        r = run(["cmake", "-S", tree, "-B", build_dir, "-DCMAKE_BUILD_TYPE=Release",
                 "-DHITRACK_BUILD_BENCHMARKS=OFF"])
        if r.returncode != 0:
            log(r.stdout)
            return 1
    log("building the unmutated tree in %s ..." % build_dir)
    ok, tail = build(tree, build_dir, args.jobs)
    if not ok:
        log("the unmutated copy does not build:\n" + tail)
        return 1
    log("built (%.0f s)" % (time.time() - start))
    if args.build_only:
        return 0
    if not args.skip_baseline:
        t0 = time.time()
        base = run_suite(build_dir, args.jobs, args.timeout)
        log("unmutated suite: %s (%.0f s)" % ("pass" if not base else "FAIL " + ", ".join(base),
                                               time.time() - t0))
        if base:
            return 1

    rows, bad = [], False
    for m in mutations:
        t0 = time.time()
        path = os.path.join(tree, m.file)
        with open(path, encoding="utf-8") as f:
            text = f.read()
        if text.count(m.original) != 1:
            log("%s: original text not found once in the copy" % m.name)
            return 1
        try:
            with open(path, "w", encoding="utf-8") as f:
                f.write(text.replace(m.original, m.replacement))
            ok, tail = build(tree, build_dir, args.jobs)
            caught = run_suite(build_dir, args.jobs, args.timeout) if ok else None
        finally:
            with open(path, "w", encoding="utf-8") as f:
                f.write(text)
        if caught is None:
            log("%s: the mutated copy does not build (fix the mutation):\n%s" % (m.name, tail))
            rows.append((m, ["(does not build)"]))
            bad = True
        else:
            rows.append((m, caught))
            bad |= not caught
        log("%-38s %4.0f s  %s" % (m.name, time.time() - t0,
                                   ", ".join(rows[-1][1]) if rows[-1][1] else "NOT CAUGHT"))
    # leave the copy's build matching the unmutated tree
    build(tree, build_dir, args.jobs)

    elapsed = time.time() - start
    lines = ["| mutation | file | caught by |", "|---|---|---|"]
    for m, caught in rows:
        lines.append("| `%s`: %s | `%s` | %s |" % (
            m.name, m.description, m.file,
            ", ".join("`%s`" % c for c in caught) if caught else "**NOT CAUGHT**"))
    table = "\n".join(lines)
    log("\n" + table + "\n\n%d mutations, %d caught, %.0f min" %
        (len(rows), sum(1 for _, c in rows if c and c != ["(does not build)"]), elapsed / 60))
    if args.markdown:
        with open(args.markdown, "w", encoding="utf-8") as f:
            f.write(table + "\n")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
