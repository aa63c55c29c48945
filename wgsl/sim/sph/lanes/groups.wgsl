// The density groups of the lane path: the list's sizes (gen/lanes.wgsl, declared in
// pywgsmoke/sim/lanes.py), the path's switches, and the sorted range a group is cut from.
#include "gen/lanes.wgsl"

// The path's switches (pipeline constants, as common.wgsl's; sim/lanes.py sets them):
// The density pass lists neighbours for the force pass (SimParams.neighbour_list, where the
// list fits the device).
override NEIGHBOUR_LIST: bool = true;
// The density pipeline for groups of at most GROUP_SIZE particles (lanes/density.wgsl): one
// vec4 of lanes, the second vec4's arithmetic and list stores compiled out.
override FOUR_LANES: bool = false;
// Cells of at least this many particles are searched in wide groups of 2 GROUP_SIZE
// (lanes/density.wgsl): that dense, their lists would not fit. (SimParams.wide_cell; a test
// turns it off to compare.)
override WIDE_CELL: u32 = 10u;

// The sorted range a density group is cut from (lanes/order_copy.wgsl: grid_order_copy_groups),
// given a cell index and its range (starts[key], starts[key + 1]): a cell of WIDE_CELL or more
// particles alone (its wide groups, lanes/density.wgsl); otherwise the cell and its x-neighbour, the pair
// (2m, 2m + 1) of its row, when that one is not so full either: groups of up to 2 GROUP_SIZE
// over both cells, whose box spans two cells but whose every candidate load serves twice the
// lanes; else the cell alone. The including file declares `u` and `starts` (the
// StartIndexList is dense, so a pair is one range).
fn group_range(key: u32, cell: vec2<u32>) -> vec2<u32> {
    let x = key % u.grid_dims.x;
    if (cell.y - cell.x >= WIDE_CELL || (x | 1u) >= u.grid_dims.x) {
        return cell;
    }
    // The partner's range: after this cell for an even x, before it for an odd one (one load,
    // at an index that is in range either way).
    let even = (x & 1u) == 0u;
    let far = starts[select(key - 1u, key + 2u, even)];
    let pair = select(vec2<u32>(far, cell.y), vec2<u32>(cell.x, far), even);
    let other = select(cell.x - pair.x, pair.y - cell.y, even);
    if (other >= WIDE_CELL) {
        return cell;
    }
    return pair;
}
