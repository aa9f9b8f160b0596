// Included after a pass declares brick_neighbours (B_SURFACE_BRICK_NEIGHBOURS): addressing the
// point at local l + o (o in {-1,0,1}^3) of brick b, which may lie in a neighbouring brick.
uint point_at(uint b, ivec3 l, ivec3 o) {
  ivec3 q = l + o;
  ivec3 side = ivec3(greaterThanEqual(q, ivec3(8))) - ivec3(lessThan(q, ivec3(0)));
  uint bb = brick_neighbours[b * 27u + uint(13 + side.x + 3 * side.y + 9 * side.z)];
  if (bb == SURFACE_NO_BRICK) return SURFACE_NO_BRICK;
  return bb * SURFACE_BRICK_POINTS + local_index(q & 7);
}
ivec3 corner_offset(uint k) { return ivec3(k & 1u, (k >> 1) & 1u, (k >> 2) & 1u); }
