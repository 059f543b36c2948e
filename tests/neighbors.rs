//! The cell-list search against its obviously correct O(N^2) twin, on edge
//! cases: points exactly at the radius, empty cells, one particle, clusters.

use mpsbench::neighbors::{naive_neighbors, CellList, NeighborList};
use proptest::prelude::*;

/// Both cell sizes the search supports: the radius (3x3 cells visited) and
/// half of it (5x5, as the solver uses).
fn check(pos: &[[f64; 2]], radius: f64) {
    for cell in [radius, 0.5 * radius] {
        let mut cells = CellList::default();
        cells.build(pos, cell);
        let mut nbr = NeighborList::default();
        nbr.build(&cells, pos, radius, |_| true);
        for i in 0..pos.len() {
            let mut fast = nbr.of(i).to_vec();
            fast.sort_unstable();
            assert_eq!(
                fast,
                naive_neighbors(pos, i, radius),
                "particle {i}, cell {cell}"
            );
        }
    }
}

#[test]
#[should_panic(expected = "above twice the cell size")]
fn a_radius_beyond_two_cells_is_refused() {
    let pos = [[0.0, 0.0], [1.0, 0.0]];
    let mut cells = CellList::default();
    cells.build(&pos, 0.4);
    NeighborList::default().build(&cells, &pos, 1.0, |_| true);
}

#[test]
fn points_exactly_at_the_radius_are_excluded() {
    // Spacing 0.5 with radius 1.0: (0,0)-(1,0) is exactly at the radius.
    let pos: Vec<[f64; 2]> = (0..5)
        .flat_map(|i| (0..5).map(move |j| [i as f64 * 0.5, j as f64 * 0.5]))
        .collect();
    check(&pos, 1.0);
    let mut cells = CellList::default();
    cells.build(&pos, 1.0);
    let mut nbr = NeighborList::default();
    nbr.build(&cells, &pos, 1.0, |_| true);
    // Particle 0 at the corner: neighbours at distance 0.5 (2) and 0.707 (1) only.
    assert_eq!(nbr.of(0).len(), 3);
}

#[test]
fn empty_cells_and_far_clusters() {
    let mut pos = vec![
        [0.0, 0.0],
        [0.05, 0.0],
        [10.0, 10.0],
        [10.0, 10.09],
        [5.0, 0.0],
    ];
    check(&pos, 0.1);
    pos.push([-3.0, 7.0]);
    check(&pos, 0.1);
}

#[test]
fn one_particle_and_none() {
    check(&[[1.0, 2.0]], 0.3);
    check(&[], 0.3);
}

#[test]
fn only_searching_rows_are_filled() {
    let pos = vec![[0.0, 0.0], [0.1, 0.0], [0.2, 0.0]];
    let mut cells = CellList::default();
    cells.build(&pos, 0.15);
    let mut nbr = NeighborList::default();
    nbr.build(&cells, &pos, 0.15, |i| i == 1);
    assert_eq!(nbr.of(0).len(), 0);
    assert_eq!(nbr.of(1).len(), 2);
    assert_eq!(nbr.of(2).len(), 0);
}

#[test]
fn coincident_points_are_neighbours_of_each_other() {
    let pos = vec![[0.3, 0.3], [0.3, 0.3], [0.35, 0.3], [0.9, 0.9]];
    check(&pos, 0.1);
}

#[test]
fn misses_after_the_last_neighbour_do_not_overwrite_it() {
    // Radius 0.1 (cells of 0.1): particle 0's only neighbour (1) comes
    // first in cell order, the candidates of the next cell (2, 3) are all
    // misses and are written at the cursor of a full row.
    let pos = vec![[0.15, 0.05], [0.12, 0.05], [0.26, 0.05], [0.28, 0.05]];
    let mut cells = CellList::default();
    cells.build(&pos, 0.1);
    let mut nbr = NeighborList::default();
    nbr.build(&cells, &pos, 0.1, |_| true);
    assert_eq!(nbr.of(0), &[1]);
    check(&pos, 0.1);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn random_clouds_match_naive(pts in prop::collection::vec((0.0f64..1.0, 0.0f64..1.0), 0..200), r in 0.02f64..0.3) {
        let pos: Vec<[f64; 2]> = pts.into_iter().map(|(x, y)| [x, y]).collect();
        check(&pos, r);
    }
}
