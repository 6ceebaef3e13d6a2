// The gathered volume's record tree (reference/gather.py); LEAF, FAN, LEVELS, K_CELL,
// OPEN_FROM and OPEN_TO are defines from that module.
#include "sh.glsl"

// Storage index of the leaf at (column, row) of its map's leaves: the tops are row-major,
// `top_columns` to a row, and each record's FAN x FAN children follow one another.
int leaf_index(ivec2 leaf, int top_columns) {
    int scale = 1;
    for (int k = 1; k < LEVELS; k++) scale *= FAN;
    ivec2 top = leaf / scale;
    int index = top.y * top_columns + top.x;
    for (int k = LEVELS - 2; k >= 0; k--) {
        scale /= FAN;
        ivec2 at = (leaf / scale) % FAN;
        index = index * FAN * FAN + at.y * FAN + at.x;
    }
    return index;
}
