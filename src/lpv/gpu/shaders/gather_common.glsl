// The gathered volume's record tree (reference/gather.py); LEAF, FAN1, FAN2, K_CELL,
// OPEN_FROM and OPEN_TO are defines from that module.
#include "sh.glsl"

// Storage index of the level-0 record at (column, row) of its map's level 0.
int leaf_index(ivec2 leaf, int top_columns) {
    ivec2 middle = leaf / FAN1;
    ivec2 top = middle / FAN2;
    int m = (top.y * top_columns + top.x) * FAN2 * FAN2 + (middle.y % FAN2) * FAN2 + middle.x % FAN2;
    return m * FAN1 * FAN1 + (leaf.y % FAN1) * FAN1 + leaf.x % FAN1;
}
