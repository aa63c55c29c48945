// The sorted range a density group is cut from (sim/grid/order_copy.wgsl: grid_order_copy), given a cell
// index and its range (starts[key], starts[key + 1]): a cell of WIDE_CELL or more particles
// alone (its wide groups, sim/sph/lanes/density.wgsl); otherwise the cell and its x-neighbour, the pair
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
