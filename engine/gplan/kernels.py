"""The A* search's inner loops, compiled (numba): what `engine.gplan.astar` does per edge and sub-step.

The search in a flow that changes integrates a million sub-steps of a hundred thousand
edges in a few hundred calls; written as numpy array operations each call paid some fifty
of numpy's fixed costs, and those, not the arithmetic, were most of the search (README,
plan time). Here each call is one loop per edge. The flow is still sampled by
`FlowInFrame` between the two halves of a call (`midpoints_rows`, then `step_pool`; `midpoints`,
then `walk`; `pieces`, then `piece_times`), so any forecast the engine reads works unchanged.

The arithmetic is the numpy version's, operation for operation (no fused multiply-adds,
no reordered sums: tests/gplan/test_kernels.py), so a route is the same to the bit as before
(tests/gplan/test_astar_exact.py holds the search to a Dijkstra through the same sub-steps).
Compiled on first use and cached beside this file (numba's `cache=True`): some twenty seconds
of CPU once (`engine/gplan/warm.py`, which `make test` runs first), then under a second a process.
"""
from __future__ import annotations

import numpy as np
import numba

from engine.glider import steering


def njit(*args, **kwargs):
    """numba.njit, cached beside this file where it can be (cache=True); where no cache can be written (an install
    the user cannot write, and no home to cache in) compiled afresh in each process instead."""
    def compile_(f):
        try:
            return numba.njit(*args, **kwargs)(f)
        except RuntimeError:    # numba: "cannot cache function ...: no locator available for file ..."
            return numba.njit(*args, **{k: v for k, v in kwargs.items() if k != "cache"})(f)
    return compile_


# FlowStatus.OK and OUT_OF_TIME and astar's causes are passed in by astar: one definition each. So is the
# glider's ground speed along a line (steering.made_good) and when it cannot be made (steering.saturated):
# compiled here from the same functions.
_along_line = njit(cache=True)(steering.made_good)
_saturated = njit(cache=True)(steering.saturated)


@njit(cache=True, inline="always")
def _made_good(ex, ey, u, v, s):
    """The ground speed along unit (ex, ey) at through-water speed s in the current (u, v), and whether the
    glider makes way along it at all (the cross-current cancelled, the speed above a thousandth of s)."""
    along, cross = ex * u + ey * v, ex * v - ey * u
    speed = _along_line(along, cross, s)
    return speed, not _saturated(cross, s) and speed > 1e-3 * s


@njit(cache=True)
def midpoints(x0, y0, ex, ey, rem, t, w, sub, steps):
    """The next `steps` sub-steps' midpoints (x, y, time), edge by edge, placed with each edge's last ground
    speed w (astar._Search._substep); `rem` is what is left of each edge."""
    n = x0.size
    px, py, pt = np.empty(n * steps), np.empty(n * steps), np.empty(n * steps)
    for e in range(n):
        _place(x0[e], y0[e], ex[e], ey[e], rem[e], t[e], w[e], sub, steps, px, py, pt, e * steps)
    return px, py, pt


@njit(cache=True)
def midpoints_rows(rows, x0, y0, ex, ey, length, d, t, w, sub, steps):
    """`midpoints` of the pool's `rows` (astar._Pool), each from where it has got to (d along it)."""
    n = rows.size
    px, py, pt = np.empty(n * steps), np.empty(n * steps), np.empty(n * steps)
    for e in range(n):
        r = rows[e]
        _place(x0[r] + ex[r] * d[r], y0[r] + ey[r] * d[r], ex[r], ey[r], length[r] - d[r], t[r], w[r], sub, steps,
               px, py, pt, e * steps)
    return px, py, pt


@njit(cache=True)
def placed_again(u, v, x0, y0, ex, ey, s, rem, t, w, sub, steps):
    """The midpoints placed again with the ground speeds the flow sampled at the last ones (u, v) gives, each
    sub-step starting where the ones before it end (a sub-step where the glider makes no way: at w)."""
    n = x0.size
    px, py, pt = np.empty(n * steps), np.empty(n * steps), np.empty(n * steps)
    for e in range(n):
        before = 0.0
        for k in range(steps):
            i = e * steps + k
            speed, moving = _made_good(ex[e], ey[e], u[i], v[i], s[e])
            ahead = speed if moving else w[e]
            begin = min(before, rem[e])
            dt = min(sub, (rem[e] - begin) / ahead)
            mid = begin + 0.5 * ahead * dt
            px[i], py[i], pt[i] = x0[e] + ex[e] * mid, y0[e] + ey[e] * mid, t[e] + sub * k + 0.5 * dt
            before += ahead * sub
    return px, py, pt


@njit(cache=True, inline="always")
def _place(x0, y0, ex, ey, rem, t, w, sub, steps, px, py, pt, at):
    wsub, half = w * sub, 0.5 * w
    for k in range(steps):
        begin = min(wsub * k, rem)
        dt = min(sub, (rem - begin) / w)
        mid = begin + half * dt
        px[at + k] = x0 + ex * mid
        py[at + k] = y0 + ey * mid
        pt[at + k] = t + sub * k + 0.5 * dt


@njit(cache=True, inline="always")
def _walk(u, v, status, px, py, at, ex, ey, s, rem, t, w, sub, steps, usable, cell, i0, j0, nx, ny, ok,
          out_of_time, land_cause, current_cause):
    """One edge's sub-steps in order, each crossed in the closed form with the flow sampled at its midpoint,
    until it is blocked (an unusable node or a forecast with no value: land_cause; a current the glider cannot
    cross: current_cause) or finishes: (distance made, time after, ground speed, finished, cause, samples past
    the forecast's end)."""
    made, tk, last, late = 0.0, t, w, 0
    for k in range(steps):
        i = at + k
        speed, moving = _made_good(ex, ey, u[i], v[i], s)
        beyond = status[i] == out_of_time
        if beyond:
            late += 1
        ci, cj = np.rint(px[i] / cell) - i0, np.rint(py[i] / cell) - j0
        on_grid = ci >= 0 and ci < nx and cj >= 0 and cj < ny
        land = (status[i] != ok and not beyond) or not (on_grid and usable[int(cj) * nx + int(ci)])
        step = speed * sub
        left = rem - made
        if land or not moving:
            return made, tk, last if k > 0 else w, False, land_cause if land else current_cause, late
        if left <= step:
            return rem, tk + left / speed, speed, True, 0, late
        made += step
        tk += sub
        last = speed
    return made, tk, last, False, 0, late


@njit(cache=True)
def walk(u, v, status, px, py, ex, ey, s, rem, t, w, sub, steps, usable, cell, i0, j0, nx, ny, ok, out_of_time,
         land_cause, current_cause):
    """`_walk` for every edge: arrays (made, time after, ground speed, finished, cause) and the samples past the
    forecast's end."""
    n = ex.size
    made, t_out, w_out = np.empty(n), np.empty(n), np.empty(n)
    fin, cause = np.zeros(n, dtype=np.bool_), np.zeros(n, dtype=np.int8)
    late = 0
    for e in range(n):
        made[e], t_out[e], w_out[e], fin[e], cause[e], beyond = _walk(
            u, v, status, px, py, e * steps, ex[e], ey[e], s[e], rem[e], t[e], w[e], sub, steps, usable, cell,
            i0, j0, nx, ny, ok, out_of_time, land_cause, current_cause)
        late += beyond
    return made, t_out, w_out, fin, cause, late


@njit(cache=True, inline="always")
def _stale(a, b, parent, pg, g):
    """Whether the label at node b came over an edge from node a that left a label a no longer has."""
    return parent[b] == a and pg[b] != g[a]


@njit(cache=True)
def stale(src, dst, parent, pg, g):
    """astar._Labels.stale: `_stale` for each edge src -> dst."""
    out = np.empty(src.size, dtype=np.bool_)
    for e in range(src.size):
        out[e] = _stale(src[e], dst[e], parent, pg, g)
    return out


@njit(cache=True)
def due_rows(cand, until, src, dst, lb, kl, g0, check, t, final, g, parent, pg):
    """The pool's rows `cand` to step now (astar._Search._bands_lazy's step): each dropped (t = inf) that can no
    longer improve its node or that left a label its node no longer has, and of the rest those whose key bound is
    below `until`, or whose node's label still came from the one this edge's node had before (`check`)."""
    due = np.empty(cand.size, dtype=np.int64)
    n = 0
    for e in range(cand.size):
        r = cand[e]
        a, b = src[r], dst[r]
        checking = check[r] == 1 and _stale(a, b, parent, pg, g)
        if final[b] or (lb[r] >= g[b] and not checking) or g[a] != g0[r]:
            t[r] = np.inf
        elif kl[r] < until or checking:
            due[n] = r
            n += 1
    return due[:n]


@njit(cache=True)
def advance(due, u, v, status, px, py, ex, ey, s, length, d, t, w, limit, t_end, sub, steps, usable, cell, i0, j0,
            nx, ny, ok, out_of_time, land_cause, current_cause, slow_cause, horizon_cause, counts):
    """The pool's rows `due` one call of sub-steps further (`_walk`, with the flow sampled at `midpoints_rows`):
    those still under way moved on (d, t, w), the rest ended (t = inf). An edge slower than its limit or ending
    after the horizon is blocked too; each blocked edge is counted in `counts` by cause. Returns the rows that
    finished and when, the rows still under way, the rows ended (finished or blocked), and the samples past
    the forecast's end."""
    n = due.size
    done, when = np.empty(n, dtype=np.int64), np.empty(n)
    on, gone = np.empty(n, dtype=np.int64), np.empty(n, dtype=np.int64)
    nd = no = ng = 0
    late = 0
    for e in range(n):
        r = due[e]
        made, tn, wn, fin, cause, beyond = _walk(
            u, v, status, px, py, e * steps, ex[r], ey[r], s[r], length[r] - d[r], t[r], w[r], sub, steps, usable,
            cell, i0, j0, nx, ny, ok, out_of_time, land_cause, current_cause)
        late += beyond
        if cause == 0 and tn > limit[r]:
            cause = slow_cause
        if cause == 0 and tn > t_end:
            cause = horizon_cause
        if cause != 0:
            counts[cause] += 1
        if cause == 0 and not fin:
            d[r] += made
            t[r] = tn
            w[r] = wn
            on[no] = r
            no += 1
            continue
        if cause == 0:
            done[nd] = r
            when[nd] = tn
            nd += 1
        t[r] = np.inf
        gone[ng] = r
        ng += 1
    return done[:nd], when[:nd], on[:no], gone[:ng], late


@njit(cache=True, inline="always")
def _seek(x, xp, r, lo):
    """The interval [j, j + 1] of row r of the increasing table xp that holds x, searched from lo outward
    (-1 before the row, its last index after it)."""
    m = xp.shape[1]
    if x < xp[r, 0]:
        return -1
    if x >= xp[r, m - 1]:
        return m - 1
    lo = min(max(lo, 0), m - 2)
    step = 1
    if xp[r, lo] <= x:
        hi = lo + 1
        while xp[r, hi] <= x:
            lo = hi
            hi = min(hi + step, m - 1)
            step *= 2
    else:
        hi = lo
        lo = max(lo - step, 0)
        while xp[r, lo] > x:
            hi = lo
            step *= 2
            lo = max(lo - step, 0)
    while hi - lo > 1:
        mid = (lo + hi) >> 1
        if xp[r, mid] <= x:
            lo = mid
        else:
            hi = mid
    return lo


@njit(cache=True, inline="always")
def _lerp(x, xp, fp, r, j):
    """np.interp(x, xp[r], fp[r]) in the interval j `_seek` found."""
    m = xp.shape[1]
    if j < 0:
        return fp[r, 0]
    if j >= m - 1:
        return fp[r, m - 1]
    slope = (fp[r, j + 1] - fp[r, j]) / (xp[r, j + 1] - xp[r, j])
    return slope * (x - xp[r, j]) + fp[r, j]


# The tables arrive as tuples, and each kernel unpacks them once before its loop: a tuple of arrays handed on
# inside the loop cost numba its members' reference counts every time (50 us for 156 edges where 3 us did).


@njit(cache=True, inline="always")
def _soonest(at, made, t0, dt, index, per_m, r, t, distance):
    """astar._Progress: the soonest row r can have made good `distance` from time t. Its times start every dt
    from t0 (the interval holding t is found directly), and `index` says where to start looking for the one
    holding a distance (per_m of them a metre)."""
    x = t - t0
    y = _lerp(x, at, made, r, _seek(x, at, r, int(x / dt))) + distance
    b = min(int(y * per_m[r]), index.shape[1] - 1)
    return t0 + _lerp(y, made, at, r, _seek(y, made, r, index[r, b]))


@njit(cache=True, inline="always")
def _key(cost, b, t, h, clock, c_at, c_made, c_t0, c_dt, c_index, c_per_m, ahead):
    """The key of a label at node b costing `cost`, reached at time t: cost + the node's bound h, or with `clock`
    the larger of it and the clock's (astar._Clock: the soonest it can make good `ahead[b]` from t, less t)."""
    if clock:
        return cost + max(h[b], _soonest(c_at, c_made, c_t0, c_dt, c_index, c_per_m, 0, t, ahead[b]) - t)
    return cost + h[b]


@njit(cache=True)
def keys(nodes, cost, t, h, clock, clock_table, ahead):
    """astar._Labels.key_of: `_key` of labels at `nodes` costing `cost`, reached at times t."""
    c_at, c_made, c_t0, c_dt, c_index, c_per_m = clock_table
    out = np.empty(nodes.size)
    for e in range(nodes.size):
        out[e] = _key(cost[e], nodes[e], t[e], h, clock, c_at, c_made, c_t0, c_dt, c_index, c_per_m, ahead)
    return out


@njit(cache=True)
def soonest(table, row, t, distance):
    """`_soonest` for each (row, t, distance)."""
    at, made, t0, dt, index, per_m = table
    out = np.empty(t.size)
    for e in range(t.size):
        out[e] = _soonest(at, made, t0, dt, index, per_m, row[e], t[e], distance[e])
    return out


@njit(cache=True)
def bounds(rows, length, d, t, s, off, price, row, dst, lb, kl, g, flow_max, reach, reach_table, h, clock,
           clock_table, ahead):
    """The pool's `rows`' lower bounds on cost (lb) and key (kl), from the soonest each can arrive: by the reach
    table (`reach`: astar._Search._reach) or at s + the largest current; the key adds the node's bound h, or
    with `clock` the larger of it and the clock's (astar._Clock) from when the edge can arrive. An edge whose
    bound already costs no less than its node's label g will be dropped (astar._Pool): its bounds are left at
    the first that shows it, unrefined."""
    at, made, t0, dt, index, per_m = reach_table
    c_at, c_made, c_t0, c_dt, c_index, c_per_m = clock_table
    for e in range(rows.size):
        q = rows[e]
        rem = length[q] - d[q]
        b = dst[q]
        soon = t[q] + rem / (s[q] + flow_max)
        cost = off[q] + price[q] * soon
        if reach and cost < g[b]:
            soon = _soonest(at, made, t0, dt, index, per_m, row[q], t[q], rem)
            cost = off[q] + price[q] * soon
        lb[q] = cost
        if clock and cost < g[b]:       # `_key`'s arithmetic, written out in the search's hottest loop
            kl[q] = cost + max(h[b], _soonest(c_at, c_made, c_t0, c_dt, c_index, c_per_m, 0, soon, ahead[b]) - soon)
        else:
            kl[q] = cost + h[b]


# --- a steady flow: whole edges in pieces of space (astar._Search._integrate) ----------------------------------


@njit(cache=True)
def pieces(x0, y0, t0, ex, ey, length, piece_m):
    """Every edge cut into equal pieces of at most piece_m: the pieces' midpoints (x, y, the edge's time), each
    edge's first piece and count, and each piece's edge, length and midpoint's distance along its edge."""
    m = x0.size
    count = np.empty(m, dtype=np.int64)
    for e in range(m):
        count[e] = max(np.int64(np.ceil(length[e] / piece_m - 1e-9)), 1)
    total = 0
    first = np.empty(m, dtype=np.int64)
    for e in range(m):
        first[e] = total
        total += count[e]
    px, py, pt = np.empty(total), np.empty(total), np.empty(total)
    edge, step, along = np.empty(total, dtype=np.int64), np.empty(total), np.empty(total)
    for e in range(m):
        size = length[e] / count[e]
        for k in range(count[e]):
            i = first[e] + k
            mid = (k + 0.5) * size
            px[i], py[i], pt[i] = x0[e] + ex[e] * mid, y0[e] + ey[e] * mid, t0[e]
            edge[i], step[i], along[i] = e, size, mid
    return px, py, pt, first, count, edge, step, along


@njit(cache=True)
def piece_times(u, v, ex, ey, s, edge, first, count, step, steep_change):
    """Each piece crossed in the closed form with the flow at its midpoint: (time, whether it can be crossed,
    whether it is steep: its ground speed changes by more than steep_change of itself to a piece beside it on
    the same edge, is below half the glider's, or a piece beside it cannot be crossed)."""
    n = u.size
    speed, ok = np.empty(n), np.empty(n, dtype=np.bool_)
    tau, steep = np.empty(n), np.zeros(n, dtype=np.bool_)
    for i in range(n):
        e = edge[i]
        speed[i], ok[i] = _made_good(ex[e], ey[e], u[i], v[i], s[e])
        tau[i] = step[i] / (speed[i] if ok[i] else 1.0)
    for e in range(first.size):
        a, b = first[e], first[e] + count[e]
        for i in range(a, b):
            jump_before = abs(speed[i] - speed[i - 1]) if i > a else 0.0
            jump_after = abs(speed[i + 1] - speed[i]) if i + 1 < b else 0.0
            near = not ok[i] or (i > a and not ok[i - 1]) or (i + 1 < b and not ok[i + 1])
            steep[i] = near or max(jump_before, jump_after) > steep_change * abs(speed[i]) or \
                speed[i] < 0.5 * s[e]
    return tau, ok, steep


@njit(cache=True)
def subpieces(j, x0, y0, ex, ey, edge, step, along, parts):
    """The steep pieces `j` again in `parts` equal parts: their midpoints (x, y)."""
    qx, qy = np.empty(j.size * parts), np.empty(j.size * parts)
    for a in range(j.size):
        i = j[a]
        e = edge[i]
        for k in range(parts):
            mid = along[i] + ((k + 0.5) / parts - 0.5) * step[i]
            qx[a * parts + k], qy[a * parts + k] = x0[e] + ex[e] * mid, y0[e] + ey[e] * mid
    return qx, qy


@njit(cache=True)
def subpiece_times(j, su, sv, sst, ex, ey, s, edge, step, parts, tau, ok, status):
    """The steep pieces' times (tau), crossings (ok) and statuses from their parts' flow (su, sv, sst): a piece
    is crossed if every part is, in the sum of its parts' times, and (where any part's status is not OK) takes
    its parts' worst status."""
    any_status = False
    for a in range(sst.size):
        if sst[a] != 0:
            any_status = True
            break
    for a in range(j.size):
        i = j[a]
        e = edge[i]
        total, crossed, worst = 0.0, True, sst[a * parts]
        for k in range(parts):
            q = a * parts + k
            speed, moving = _made_good(ex[e], ey[e], su[q], sv[q], s[e])
            crossed = crossed and moving
            worst = max(worst, sst[q])
            part = step[i] / parts / (speed if moving else 1.0)
            total = part if k == 0 else total + part
        tau[i], ok[i] = total, crossed
        if any_status:
            status[i] = worst


@njit(cache=True, inline="always")
def _sum_as_numpy(a, start, n):
    """a[start:start + n] summed as np.add.reduceat sums a segment: its first element plus numpy's pairwise sum
    of the rest (8 accumulators from 8 on), so that a route is the same to the bit as numpy's."""
    total = a[start]
    rest = n - 1
    if rest < 8:
        part = 0.0
        for i in range(start + 1, start + n):
            part += a[i]
        return total + part
    b = start + 1
    r0, r1, r2, r3, r4, r5, r6, r7 = a[b], a[b + 1], a[b + 2], a[b + 3], a[b + 4], a[b + 5], a[b + 6], a[b + 7]
    i = 8
    while i < rest - rest % 8:
        r0 += a[b + i]
        r1 += a[b + i + 1]
        r2 += a[b + i + 2]
        r3 += a[b + i + 3]
        r4 += a[b + i + 4]
        r5 += a[b + i + 5]
        r6 += a[b + i + 6]
        r7 += a[b + i + 7]
        i += 8
    part = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < rest:
        part += a[b + i]
        i += 1
    return total + part


@njit(cache=True)
def edge_times(tau, ok, status, t0, length, s, first, count, t_end, slow_factor, ok_status, out_of_time,
               land_cause, current_cause, slow_cause, horizon_cause):
    """Each edge's arrival (t0 + its pieces' times) and cause (0: arrived; the first piece that cannot be crossed
    says why: an unusable forecast value or a current; then too slow, or after the horizon: inf), and the
    pieces past the forecast's end."""
    m = first.size
    arrival, cause = np.empty(m), np.zeros(m, dtype=np.int8)
    late = 0
    any_status = False
    for i in range(status.size):
        if status[i] != 0:
            any_status = True
        if status[i] == out_of_time:
            late += 1
    times = np.empty(tau.size)
    for e in range(m):
        for i in range(first[e], first[e] + count[e]):
            land = any_status and status[i] != ok_status and status[i] != out_of_time
            crossed = ok[i] and not land
            times[i] = tau[i] if crossed else np.inf
            if not crossed and cause[e] == 0:
                cause[e] = land_cause if land else current_cause
        arrival[e] = t0[e] + _sum_as_numpy(times, first[e], count[e])
        if cause[e] == 0 and arrival[e] > t0[e] + slow_factor * length[e] / s[e]:
            cause[e] = slow_cause
        if cause[e] == 0 and arrival[e] > t_end:
            cause[e] = horizon_cause
        if cause[e] != 0:
            arrival[e] = np.inf
    return arrival, cause, late


# --- the pool of edges under way (astar._Pool) ------------------------------------------------------------------


@njit(cache=True, inline="always")
def _guess(ex, ey, u, v, s):
    """The closed-form ground speed along (ex, ey) in the current (u, v) at speed s, at least s / 10: where an
    edge's first sub-steps' midpoints are placed (astar._Search._speed_guess)."""
    along, cross = ex * u + ey * v, ex * v - ey * u
    return max(_along_line(along, cross, s), 0.1 * s)


@njit(cache=True)
def speed_guess(ex, ey, u, v, s):
    """`_guess` for each edge, at its speed s."""
    out = np.empty(ex.size)
    for e in range(ex.size):
        out[e] = _guess(ex[e], ey[e], u[e], v[e], s[e])
    return out


@njit(cache=True)
def fill_pool(f, i, a, src, dst, node_x, node_y, ex, ey, length, tg, g, fu, fv, s, price, k, row, check,
              slow_factor):
    """The pool's rows from a on (astar._Pool.FLOATS, then src, dst, k, row, check): edges leaving nodes src,
    each from its label (cost g, time tg) at speed s and price, not yet under way, bounded later."""
    for e in range(src.size):
        c, q = a + e, src[e]
        t = tg[q]
        f[0, c], f[1, c], f[2, c], f[3, c], f[4, c], f[5, c] = node_x[q], node_y[q], ex[e], ey[e], length[e], 0.0
        f[6, c], f[7, c], f[8, c] = t, _guess(ex[e], ey[e], fu[e], fv[e], s), t + slow_factor * length[e] / s
        f[9, c], f[10, c], f[11, c], f[12, c], f[13, c], f[14, c] = s, price, g[q] - price * t, 0.0, 0.0, g[q]
        i[0, c], i[1, c], i[2, c], i[3, c], i[4, c] = q, dst[e], k, row[e], check[e]


@njit(cache=True)
def compacted(f, i, size, t_row):
    """The pool's rows still under way (t finite) moved to its front, in order: how many."""
    keep = np.empty(size, dtype=np.int64)
    n = 0
    for c in range(size):
        if np.isfinite(f[t_row, c]):
            keep[n] = c
            n += 1
    for r in range(f.shape[0]):         # a row of the table at a time: its columns are far apart
        for c in range(n):
            f[r, c] = f[r, keep[c]]
    for r in range(i.shape[0]):
        for c in range(n):
            i[r, c] = i[r, keep[c]]
    return n


# --- the bounds' tables (astar._Search._tiled_reach) --------------------------------------------------------------


@njit(cache=True)
def tiled_rates(heading, n_along, n_spread, n_left, n_right, u_along, u_across, sv, flow_margin, spread_margin,
                largest):
    """(class x speeds + k, interval) the fastest an edge of each bound class can make good along its heading at
    speed sv[k] between the scan's times j and j + 1: U's component along it (the larger at the two times) + N's
    largest in its tiles (n_along), with flow_margin of that and spread_margin of N's spread there, at most the
    largest current; after cancelling at least the smallest cross component U then and N there can add to
    (U's range at the two times, N's from n_right to n_left); never below a thousandth of the speed."""
    classes, speeds, intervals = heading.size, sv.size, u_along.shape[1] - 1
    rates = np.empty((classes * speeds, intervals))
    for c in range(classes):
        h = heading[c]
        for j in range(intervals):
            a = max(u_along[h, j], u_along[h, j + 1]) + n_along[c]
            near = min(a + flow_margin * abs(a) + spread_margin * n_spread[c], largest)
            lo = min(u_across[h, j], u_across[h, j + 1]) + n_right[c]
            hi = max(u_across[h, j], u_across[h, j + 1]) + n_left[c]
            cancel = max(0.0, lo, -hi)
            for k in range(speeds):
                s = sv[k]
                rates[c * speeds + k, j] = max(_along_line(near, cancel, s), 1e-3 * s)
    return rates


# --- the labels (astar._Labels) -----------------------------------------------------------------------------------


@njit(cache=True)
def relax(dst, cost, arrival, src, k, g0, g, tg, parent, pk, pg, key, closed, touched, h, clock, clock_table, ahead):
    """astar._Labels.relax: edges src -> dst arriving at `arrival` for `cost` (speed k, from labels costing g0),
    the cheapest into each node (then the soonest, then the first) where it beats the node's label; its key, and
    the node open again."""
    c_at, c_made, c_t0, c_dt, c_index, c_per_m = clock_table
    changed = np.empty(dst.size, dtype=np.int64)
    m = 0
    for e in range(dst.size):
        b = dst[e]
        if touched[b]:          # improved already by this batch: beaten only by a cheaper or, as cheap, sooner edge
            take = cost[e] < g[b] or (cost[e] == g[b] and arrival[e] < tg[b])
        else:
            take = cost[e] < g[b]
            if take:
                touched[b] = True
                changed[m] = b
                m += 1
        if take:
            g[b], tg[b], parent[b], pk[b], pg[b] = cost[e], arrival[e], src[e], k[e], g0[e]
    for e in range(m):
        b = changed[e]
        touched[b] = False
        key[b] = _key(g[b], b, tg[b], h, clock, c_at, c_made, c_t0, c_dt, c_index, c_per_m, ahead)
        closed[b] = False


@njit(cache=True)
def launch_lattice(f, i, a, nodes, fu, fv, again, final, nx, ny, di, dj, ux, uy, lengths, node_x, node_y, tg, g,
                   parent, pg, classes, tile, sv, price, slow_factor):
    """The lattice edges leaving `nodes` (the flow at each as it leaves: fu, fv) into nodes not yet final, one row
    per speed from row a of the pool on (as `fill_pool`, speed by speed, node by node, heading by heading): how
    many. An edge from a node expanded before (`again`) into a label that came from the one it had then is
    checked (astar._Labels.stale). Its bound row is its tile's class along its heading (astar._Reach)."""
    c = a
    speeds = sv.size
    for k in range(speeds):
        s, p = sv[k], price[k]
        for e in range(nodes.size):
            q = nodes[e]
            qi, qj = q % nx, q // nx
            t = tg[q]
            for h in range(di.size):
                vi, vj = qi + di[h], qj + dj[h]
                if vi < 0 or vi >= nx or vj < 0 or vj >= ny:
                    continue
                v = q + dj[h] * nx + di[h]
                if final[v]:
                    continue
                # (the row as fill_pool writes it: written out here, not in a helper, which made this loop 3 x
                # slower)
                f[0, c], f[1, c], f[2, c], f[3, c], f[4, c], f[5, c] = node_x[q], node_y[q], ux[h], uy[h], \
                    lengths[h], 0.0
                f[6, c], f[7, c], f[8, c] = t, _guess(ux[h], uy[h], fu[e], fv[e], s), t + slow_factor * lengths[h] / s
                f[9, c], f[10, c], f[11, c], f[12, c], f[13, c], f[14, c] = s, p, g[q] - p * t, 0.0, 0.0, g[q]
                i[0, c], i[1, c], i[2, c], i[3, c] = q, v, k, classes[tile[q], h] * speeds + k
                i[4, c] = 1 if again[e] and _stale(q, v, parent, pg, g) else 0
                c += 1
    return c - a


@njit(cache=True)
def step_pool(due, u, v, status, px, py, f, i, t_end, sub, steps, usable, cell, i0, j0, nx, ny, ok, out_of_time,
              land_cause, current_cause, slow_cause, horizon_cause, counts, g, tg, parent, pk, pg, key, closed,
              touched, flow_max, reach, reach_table, h, clock, clock_table, ahead):
    """One sub-step call of the pool's rows `due` (astar._Search._bands_lazy's step) after the flow was sampled at their
    `midpoints_rows`: `advance`, the edges that finished relaxed into their nodes (`relax`), the rest bounded
    again (`bounds`), in that order. Returns the rows still under way, those ended (finished or blocked) that
    were being checked (astar._Pool's check), and the samples past the forecast's end."""
    x0, y0, ex, ey, length, d, t, w, limit, s, price, off, lb, kl, g0 = \
        f[0], f[1], f[2], f[3], f[4], f[5], f[6], f[7], f[8], f[9], f[10], f[11], f[12], f[13], f[14]
    src, dst, k, row, check = i[0], i[1], i[2], i[3], i[4]
    done, when, on, gone, late = advance(due, u, v, status, px, py, ex, ey, s, length, d, t, w, limit, t_end, sub,
                                         steps, usable, cell, i0, j0, nx, ny, ok, out_of_time, land_cause,
                                         current_cause, slow_cause, horizon_cause, counts)
    if done.size:
        cost = np.empty(done.size)
        for e in range(done.size):
            cost[e] = off[done[e]] + price[done[e]] * when[e]
        relax(dst[done], cost, when, src[done], k[done], g0[done], g, tg, parent, pk, pg, key, closed, touched, h,
              clock, clock_table, ahead)
    bounds(on, length, d, t, s, off, price, row, dst, lb, kl, g, flow_max, reach, reach_table, h, clock,
           clock_table, ahead)
    ended = np.empty(gone.size, dtype=np.int64)
    n = 0
    for e in range(gone.size):
        if check[gone[e]] == 1:
            ended[n] = gone[e]
            n += 1
    return on, ended[:n], late


# --- the scan (engine.gplan.flow_scan) ----------------------------------------------------------------------------


@njit(cache=True)
def largest_sum_squared(nu, nv, uu, uv):
    """max over nodes and times of |N(x) + U(t)|², as |N|² + 2 N.U + |U|² (flow_scan._largest_sum): the same
    sums as numpy's, each node against each time in one pass (numpy took 30 ms of a 0.2 s search for it)."""
    best = 0.0
    for a in range(nu.size):
        n2 = nu[a] * nu[a] + nv[a] * nv[a]
        for b in range(uu.size):
            value = n2 + 2.0 * (nu[a] * uu[b] + nv[a] * uv[b]) + (uu[b] * uu[b] + uv[b] * uv[b])
            if value > best:
                best = value
    return best
