// The guard/time-step statistics of one invocation, and their workgroup fold in a fixed order
// (maxima, the largest compression with the smallest id on ties, ordered sums). Shared by
// reduce_stats (particles -> partials) and finish_stats (partials -> stats).

struct StatsValue {
  float v2, a2, c;
  uint cid;
  float csum, ke, pe;
  uint n;
};

StatsValue stats_empty() { return StatsValue(0.0, 0.0, 0.0, NO_PARTICLE, 0.0, 0.0, 0.0, 0u); }

StatsValue stats_combine(StatsValue x, StatsValue y) {
  StatsValue r;
  r.v2 = max(x.v2, y.v2);
  r.a2 = max(x.a2, y.a2);
  bool take_y = y.c > x.c || (y.c == x.c && y.cid < x.cid);
  r.c = take_y ? y.c : x.c;
  r.cid = take_y ? y.cid : x.cid;
  r.csum = x.csum + y.csum;
  r.ke = x.ke + y.ke;
  r.pe = x.pe + y.pe;
  r.n = x.n + y.n;
  return r;
}

shared StatsValue s_stats[gl_WorkGroupSize.x];

// Tree fold over the workgroup; the result is valid in invocation 0.
StatsValue stats_fold(StatsValue mine) {
  uint t = gl_LocalInvocationID.x;
  s_stats[t] = mine;
  barrier();
  for (uint h = gl_WorkGroupSize.x / 2u; h > 0u; h >>= 1) {
    if (t < h) s_stats[t] = stats_combine(s_stats[t], s_stats[t + h]);
    barrier();
  }
  return s_stats[0];
}
