// The pair rows in vector lanes for one target, included by forces.cpp once per target
// namespace (rows_avx2, rows_avx512) with SPREADLAB_ROWS_TARGET (the target attribute's
// string), `lanes` (the kernels' namespace for that target) and V (its vector) defined: the
// whole row loop is compiled for the target, not only the law (with the law's groups alone
// compiled per target and the distance tests and sums for the base target, both widths ran
// 4-10 % slower than session 25's AVX2 loop: docs/performance.md, session 26). Uses
// forces.cpp's Entry, NearEntries, entry_owners, entry_is_far, release_entry, apply_entry and
// NearLanes.

// Rows i0 .. i1 - 1 (at most kPairRowBlock) as pair_row, but the near entries' contacts
// kLanes<V> at a time in vector lanes (the fast JKR law, kernels_lanes.h; no rolling springs):
// first the distance tests of the block's entries in one loop, then the contacts (a lane the
// lanes do not take, by the scalar path), then every row's sums and slots in entry order, so
// the same bits as pair_row row by row, at either width. Neither a test's outcome nor a row's
// end is a branch (session 29: the full case 10 % faster on 1 thread, spheres-5k 11 %).
template <class Eval>
__attribute__((target(SPREADLAB_ROWS_TARGET))) void pair_rows_lanes(const Model& m, State& s, size_t i0, size_t i1,
                                                                    double width, const RowEntries& rows,
                                                                    const Eval& eval, RowSlotChanges& changes,
                                                                    NearEntries& near) {
  NeighbourList& nb = s.nb;
  const double range = m.interaction_range;
  const uint32_t q_first = rows.begin(i0), q_last = rows.end(i1 - 1);  // the block's entries
  const uint32_t count = q_last - q_first;
  // every entry is written to near.e[n] and n counts only the near ones: the test's outcome
  // (~3 in 4 far in the paper's full case, no pattern) is not a branch
  if (near.e.size() < count) near.e.resize(count);
  // nor are the rows' ends: the block's entries in one loop, each with its row (entry_owners)
  entry_owners(rows.start, i0, i1, near.row_of);
  Entry* const out = near.e.data();
  size_t n = 0;
  const contact::History* const hist = nb.slots.hist.data();
  for (uint32_t q = q_first; q < q_last; ++q) {
    const size_t i = near.row_of[q - q_first];
    const double ri = s.sphere_radius[i];
    const Vec3 pi = s.sphere_pos[i];
    if (q + kRowsAhead < q_last) {  // the partner the test reads kRowsAhead entries on
      const uint32_t ja = nb.j[rows.at(q + kRowsAhead)];
      __builtin_prefetch(&s.sphere_pos[ja]);
      __builtin_prefetch(&s.sphere_radius[ja]);
    }
    // far_entry's test without its branch: only the rare release (a far entry that holds a
    // slot) is one (measured: the full case 3 % faster, the bench beds even; session 29)
    const uint32_t k = rows.at(q);
    const bool far = entry_is_far(s, i, k, pi, ri, range, width, nb, out[n]);
    const uint32_t j = out[n].j, slot = out[n].slot;
    if (far & (slot != 0)) [[unlikely]] release_entry(nb, k, slot, false, changes);
    // what the lanes will read of j's clump: on the way in while the other rows are tested (a
    // far entry's addresses are i's own, already in the cache)
    const size_t jn = far ? i : j;
    const size_t cj = static_cast<size_t>(s.sphere_clump[jn]);
    __builtin_prefetch(&s.vel[cj]);
    __builtin_prefetch(&s.omega[cj]);
    __builtin_prefetch(&s.clump_contact[cj]);
    __builtin_prefetch(&s.sphere_offset[jn]);
    __builtin_prefetch(hist + (slot && !far ? slot - 1 : 0));
    n += !far;
  }
  near.n = n;
  near.r.resize(n);
  NearLanes<Eval> src{m, nb, s, eval, near};
  lanes::run_groups<V>(src);
  // each row's sums from +0 in its entries' order, in one loop over the near entries
  Vec3 F[kPairRowBlock], T[kPairRowBlock];
  for (size_t q = 0; q < n; ++q) {
    const Entry& e = near.e[q];
    apply_entry(nb, e, near.r[q], F[e.i - i0], T[e.i - i0], changes);
  }
  for (size_t i = i0; i < i1; ++i) {
    s.sphere_force[i] = F[i - i0];
    s.sphere_torque[i] = T[i - i0];
  }
}

