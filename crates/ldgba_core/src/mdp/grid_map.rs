//! ASCII grid maps with a legend of label probabilities (docs/formats.md); the MDP builders on them
//! are in `grid_world`.
//!
//! A map is rows of whitespace-separated tokens, row 0 at the top, cells addressed as
//! (row, column). `.` is a free cell with the empty label, `#` a wall (not a state); any other
//! token is a legend symbol whose (AP, probability) pairs put each AP into the cell's label
//! independently with its probability.

use std::collections::HashMap;
use std::fmt;

use super::error::{MdpError, MAX_APS, MAX_STATES, MAX_UNCERTAIN_APS};
use super::validate::len_u64;

/// A parsed map: cell kinds and the label distribution of each legend symbol.
#[derive(Clone, Debug, PartialEq)]
pub struct GridMap {
    rows: usize,
    cols: usize,
    aps: Vec<String>,
    /// Symbol of each distinct cell kind; kind 0 is `.`.
    symbols: Vec<String>,
    /// Label distribution of each kind, sorted by bitmask.
    dists: Vec<Vec<(u64, f64)>>,
    /// Row-major kind index per cell; `None` is a wall. Kinds are shared so that a refined
    /// map does not copy a distribution per sub-cell.
    cells: Vec<Option<usize>>,
}

/// APs named by legends, in order of first mention, with the rules every legend obeys.
pub(crate) struct ApTable {
    pub(crate) names: Vec<String>,
    index: HashMap<String, usize>,
}

impl ApTable {
    /// Collect the APs of all entries (so an AP that no cell uses still exists for formulas).
    pub(crate) fn collect<'a>(
        entries: impl Iterator<Item = &'a [(String, f64)]>,
    ) -> Result<ApTable, MdpError> {
        let mut table = ApTable {
            names: Vec::new(),
            index: HashMap::new(),
        };
        for (ap, _) in entries.flatten() {
            if !table.index.contains_key(ap) {
                table.index.insert(ap.clone(), table.names.len());
                table.names.push(ap.clone());
            }
        }
        if table.names.len() > MAX_APS {
            return Err(MdpError::too_large(
                "number of APs in the legend",
                len_u64(table.names.len()),
                MAX_APS,
            ));
        }
        Ok(table)
    }

    /// The label distribution of one entry: the product of independent Bernoulli APs.
    pub(crate) fn distribution(
        &self,
        builder: &'static str,
        owner: &str,
        entry: &[(String, f64)],
    ) -> Result<Vec<(u64, f64)>, MdpError> {
        let mut dist = vec![(0u64, 1.0f64)];
        let mut used = 0u64;
        let mut uncertain = 0usize;
        for (ap, p) in entry {
            if ap.is_empty() {
                return Err(MdpError::param(
                    builder,
                    format!("'{owner}' has an empty AP name"),
                ));
            }
            if !(0.0..=1.0).contains(p) {
                return Err(MdpError::param(
                    builder,
                    format!("probability {p} of AP '{ap}' in '{owner}' is not in [0, 1]"),
                ));
            }
            let Some(&b) = self.index.get(ap) else {
                return Err(MdpError::param(
                    builder,
                    format!("AP '{ap}' was not collected"),
                ));
            };
            let bit = 1u64 << b;
            if used & bit != 0 {
                return Err(MdpError::param(
                    builder,
                    format!("AP '{ap}' is listed twice in '{owner}'"),
                ));
            }
            used |= bit;
            if *p == 1.0 {
                dist.iter_mut().for_each(|e| e.0 |= bit);
            } else if *p > 0.0 {
                uncertain += 1;
                if uncertain > MAX_UNCERTAIN_APS {
                    return Err(MdpError::too_large(
                        format!("number of uncertain APs of '{owner}'"),
                        len_u64(uncertain),
                        MAX_UNCERTAIN_APS,
                    ));
                }
                dist = dist
                    .into_iter()
                    .flat_map(|(l, q)| [(l, q * (1.0 - p)), (l | bit, q * p)])
                    .collect();
            }
        }
        dist.sort_by_key(|e| e.0);
        Ok(dist)
    }
}

impl GridMap {
    /// Parse a map; `legend` gives, per symbol, the (AP, probability) pairs of its cells.
    pub fn parse(map: &str, legend: &[(String, Vec<(String, f64)>)]) -> Result<GridMap, MdpError> {
        const B: &str = "GridMap::parse";
        let table = ApTable::collect(legend.iter().map(|(_, e)| e.as_slice()))?;
        let mut symbols = vec![".".to_string()];
        let mut dists = vec![vec![(0u64, 1.0f64)]];
        let mut kind: HashMap<&str, usize> = HashMap::from([(".", 0)]);
        for (symbol, entry) in legend {
            if symbol.is_empty() || symbol.chars().any(char::is_whitespace) {
                return Err(MdpError::param(
                    B,
                    format!("legend symbol {symbol:?} is empty or contains whitespace"),
                ));
            }
            if symbol == "." || symbol == "#" {
                return Err(MdpError::param(
                    B,
                    format!("legend symbol '{symbol}' is reserved (free cell / wall)"),
                ));
            }
            if kind.insert(symbol, symbols.len()).is_some() {
                return Err(MdpError::param(
                    B,
                    format!("legend symbol '{symbol}' is defined twice"),
                ));
            }
            symbols.push(symbol.clone());
            dists.push(table.distribution(B, symbol, entry)?);
        }
        let lines: Vec<&str> = map.lines().collect();
        let (Some(first), Some(last)) = (
            lines.iter().position(|l| !l.trim().is_empty()),
            lines.iter().rposition(|l| !l.trim().is_empty()),
        ) else {
            return Err(MdpError::param(B, "the map is empty"));
        };
        let mut cells = Vec::new();
        let mut cols = 0;
        let mut rows = 0;
        for (row, line) in lines.iter().take(last + 1).skip(first).enumerate() {
            let tokens: Vec<&str> = line.split_whitespace().collect();
            if tokens.is_empty() {
                return Err(map_error("blank line inside the map", row, 0));
            }
            if row == 0 {
                cols = tokens.len();
            } else if tokens.len() != cols {
                return Err(map_error(
                    format!("row has {} cells, but row 0 has {cols}", tokens.len()),
                    row,
                    tokens.len().min(cols),
                ));
            }
            for (column, token) in tokens.into_iter().enumerate() {
                if token == "#" {
                    cells.push(None);
                } else if let Some(&k) = kind.get(token) {
                    cells.push(Some(k));
                } else {
                    return Err(map_error(
                        format!("symbol '{token}' is not in the legend"),
                        row,
                        column,
                    ));
                }
            }
            rows = row + 1;
        }
        if cells.len() > MAX_STATES {
            return Err(MdpError::too_large(
                "number of map cells",
                len_u64(cells.len()),
                MAX_STATES,
            ));
        }
        Ok(GridMap {
            rows,
            cols,
            aps: table.names,
            symbols,
            dists,
            cells,
        })
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// AP names (bit i of a label is AP i), in order of first mention in the legend.
    pub fn aps(&self) -> &[String] {
        &self.aps
    }

    /// Number of non-wall cells.
    pub fn num_free(&self) -> usize {
        self.cells.iter().filter(|c| c.is_some()).count()
    }

    /// Whether (row, col) is inside the map and not a wall.
    pub fn is_free(&self, row: usize, col: usize) -> bool {
        self.kind(row, col).is_some()
    }

    /// Label distribution of a free cell; `None` for walls and cells outside the map.
    pub fn labels(&self, row: usize, col: usize) -> Option<&[(u64, f64)]> {
        self.kind(row, col)
            .and_then(|k| self.dists.get(k))
            .map(Vec::as_slice)
    }

    /// Map symbol of a cell (`#` for walls); `None` outside the map.
    pub fn symbol(&self, row: usize, col: usize) -> Option<&str> {
        let cell = self.cells.get(self.offset(row, col)?)?;
        match cell {
            None => Some("#"),
            Some(k) => self.symbols.get(*k).map(String::as_str),
        }
    }

    /// Split every cell into k×k cells with the same symbol and labels (docs/reproduction.md, Table I).
    pub fn refine(&self, k: usize) -> Result<GridMap, MdpError> {
        if k == 0 {
            return Err(MdpError::param(
                "GridMap::refine",
                "factor k must be at least 1",
            ));
        }
        let rows = self.rows.checked_mul(k);
        let cols = self.cols.checked_mul(k);
        let (rows, cols) = match (
            rows,
            cols,
            rows.zip(cols).and_then(|(r, c)| r.checked_mul(c)),
        ) {
            (Some(r), Some(c), Some(total)) if total <= MAX_STATES => (r, c),
            (_, _, total) => {
                return Err(MdpError::too_large(
                    "number of cells of the refined map",
                    total.map_or(u64::MAX, len_u64),
                    MAX_STATES,
                ))
            }
        };
        let mut cells = Vec::with_capacity(rows * cols);
        for r in 0..rows {
            for c in 0..cols {
                let cell = self.offset(r / k, c / k).and_then(|o| self.cells.get(o));
                cells.push(cell.copied().flatten());
            }
        }
        Ok(GridMap {
            rows,
            cols,
            cells,
            ..self.clone()
        })
    }

    /// Row-major offset of an in-map cell.
    pub(super) fn offset(&self, row: usize, col: usize) -> Option<usize> {
        (row < self.rows && col < self.cols).then(|| row * self.cols + col)
    }

    /// Cell kind of a free cell.
    fn kind(&self, row: usize, col: usize) -> Option<usize> {
        self.cells.get(self.offset(row, col)?).copied().flatten()
    }

    /// Free-cell number per cell (row-major), and the coordinates of each free cell.
    pub(super) fn free_cells(&self) -> (Vec<Option<usize>>, Vec<(usize, usize)>) {
        let mut number = Vec::with_capacity(self.cells.len());
        let mut coords = Vec::new();
        for (i, cell) in self.cells.iter().enumerate() {
            if cell.is_some() {
                number.push(Some(coords.len()));
                coords.push((i / self.cols.max(1), i % self.cols.max(1)));
            } else {
                number.push(None);
            }
        }
        (number, coords)
    }

    /// The cell reached by moving (dr, dc); the same cell if that leaves the map or hits a wall.
    pub(super) fn moved(&self, (r, c): (usize, usize), (dr, dc): (isize, isize)) -> (usize, usize) {
        match (r.checked_add_signed(dr), c.checked_add_signed(dc)) {
            (Some(r2), Some(c2)) if self.is_free(r2, c2) => (r2, c2),
            _ => (r, c),
        }
    }

    /// Error unless `start` is a free cell.
    pub(super) fn check_start(
        &self,
        builder: &'static str,
        (r, c): (usize, usize),
    ) -> Result<(), MdpError> {
        if r >= self.rows || c >= self.cols {
            return Err(MdpError::param(
                builder,
                format!(
                    "start cell ({r}, {c}) is outside the {}×{} map",
                    self.rows, self.cols
                ),
            ));
        }
        if !self.is_free(r, c) {
            return Err(MdpError::param(
                builder,
                format!("start cell ({r}, {c}) is a wall"),
            ));
        }
        Ok(())
    }
}

impl fmt::Display for GridMap {
    /// The map in the syntax `parse` reads (tokens separated by one space).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for r in 0..self.rows {
            let row: Vec<&str> = (0..self.cols)
                .map(|c| self.symbol(r, c).unwrap_or("?"))
                .collect();
            writeln!(f, "{}", row.join(" "))?;
        }
        Ok(())
    }
}

/// A map error at (row, column).
fn map_error(message: impl Into<String>, row: usize, column: usize) -> MdpError {
    MdpError::Map {
        message: message.into(),
        row,
        column,
    }
}
#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)] // tests: a panic is the failure report
pub(crate) mod tests {
    use super::*;

    pub(crate) type Legend = Vec<(String, Vec<(String, f64)>)>;

    pub(crate) fn legend(entries: &[(&str, &[(&str, f64)])]) -> Legend {
        entries
            .iter()
            .map(|(s, e)| {
                let e = e.iter().map(|(a, p)| (a.to_string(), *p)).collect();
                (s.to_string(), e)
            })
            .collect()
    }

    /// docs/reproduction.md case 1: bases, supply, a certain and an uncertain obstacle.
    pub(crate) fn case1() -> GridMap {
        let map = "
            .  .  .  .  B3
            .  X  .  .  .
            .  .  S  .  .
            .  .  .  O  .
            B1 .  .  .  B2
        ";
        let legend = legend(&[
            ("B1", &[("b1", 1.0)]),
            ("B2", &[("b2", 1.0)]),
            ("B3", &[("b3", 1.0)]),
            ("S", &[("sply", 0.8)]),
            ("X", &[("obs", 1.0)]),
            ("O", &[("obs", 0.1)]),
        ]);
        GridMap::parse(map, &legend).unwrap()
    }

    #[test]
    fn parses_the_case1_map() {
        let g = case1();
        assert_eq!((g.rows(), g.cols(), g.num_free()), (5, 5, 25));
        assert_eq!(g.aps(), ["b1", "b2", "b3", "sply", "obs"]);
        assert_eq!(g.labels(4, 0).unwrap(), &[(1, 1.0)]);
        assert_eq!(
            g.labels(2, 2).unwrap(),
            &[(0, 0.19999999999999996), (8, 0.8)]
        );
        assert_eq!(g.labels(0, 0).unwrap(), &[(0, 1.0)]);
        assert_eq!(g.symbol(3, 3), Some("O"));
        assert_eq!(g.labels(5, 0), None);
    }

    #[test]
    fn multiple_aps_in_one_cell() {
        let lg = legend(&[("Z", &[("a", 0.5), ("b", 0.25), ("c", 1.0), ("d", 0.0)])]);
        let g = GridMap::parse("Z", &lg).unwrap();
        assert_eq!(g.aps(), ["a", "b", "c", "d"]);
        assert_eq!(
            g.labels(0, 0).unwrap(),
            &[(4, 0.375), (5, 0.375), (6, 0.125), (7, 0.125)]
        );
    }

    #[test]
    fn map_errors_have_positions() {
        let lg = legend(&[("A", &[("a", 1.0)])]);
        let e = GridMap::parse("\n\n. A\n. Q\n\n", &lg).unwrap_err();
        assert_eq!(
            e,
            MdpError::Map {
                message: "symbol 'Q' is not in the legend".into(),
                row: 1,
                column: 1
            }
        );
        let e = GridMap::parse(". .\n. . .", &lg).unwrap_err();
        assert!(
            matches!(
                e,
                MdpError::Map {
                    row: 1,
                    column: 2,
                    ..
                }
            ),
            "{e}"
        );
        let e = GridMap::parse(". .\n\n. .", &lg).unwrap_err();
        assert!(
            matches!(
                e,
                MdpError::Map {
                    row: 1,
                    column: 0,
                    ..
                }
            ),
            "{e}"
        );
    }

    #[test]
    fn bad_legends_and_maps() {
        let cases: [(&str, Legend); 7] = [
            ("  \n \n", vec![]),
            (".", legend(&[("#", &[("a", 1.0)])])),
            (".", legend(&[("A", &[("a", 1.0)]), ("A", &[("b", 1.0)])])),
            (".", legend(&[("A B", &[("a", 1.0)])])),
            (".", legend(&[("A", &[("a", 1.5)])])),
            (".", legend(&[("A", &[("a", 0.5), ("a", 0.5)])])),
            (".", legend(&[("A", &[("", 0.5)])])),
        ];
        for (map, lg) in cases {
            let e = GridMap::parse(map, &lg).unwrap_err();
            assert!(
                matches!(
                    e,
                    MdpError::InvalidParameter {
                        builder: "GridMap::parse",
                        ..
                    }
                ),
                "{e}"
            );
        }
    }

    #[test]
    fn absurd_sizes() {
        let aps: Vec<(String, f64)> = (0..65).map(|i| (format!("p{i}"), 1.0)).collect();
        let e = GridMap::parse(".", &[("A".into(), aps)]).unwrap_err();
        assert!(
            matches!(
                e,
                MdpError::TooLarge {
                    count: 65,
                    limit: 64,
                    ..
                }
            ),
            "{e}"
        );
        let aps: Vec<(String, f64)> = (0..17).map(|i| (format!("p{i}"), 0.5)).collect();
        let e = GridMap::parse(".", &[("A".into(), aps)]).unwrap_err();
        assert!(
            matches!(
                e,
                MdpError::TooLarge {
                    count: 17,
                    limit: 16,
                    ..
                }
            ),
            "{e}"
        );
        let g = GridMap::parse(". .", &[]).unwrap();
        assert!(matches!(
            g.refine(usize::MAX).unwrap_err(),
            MdpError::TooLarge { .. }
        ));
        assert!(matches!(
            g.refine(3000).unwrap_err(),
            MdpError::TooLarge { .. }
        ));
        assert!(matches!(
            GridMap::parse(". .", &[]).unwrap().refine(0).unwrap_err(),
            MdpError::InvalidParameter { .. }
        ));
    }

    #[test]
    fn refine_copies_labels() {
        let g = case1();
        for (k, side) in [(3, 15), (5, 25), (8, 40)] {
            let r = g.refine(k).unwrap();
            assert_eq!(
                (r.rows(), r.cols(), r.num_free()),
                (side, side, side * side)
            );
            assert_eq!(r.labels(4 * k + k - 1, 0), g.labels(4, 0));
            assert_eq!(r.labels(2 * k + 1, 2 * k), g.labels(2, 2));
        }
        let w = GridMap::parse("# .", &[]).unwrap().refine(2).unwrap();
        assert_eq!(w.to_string(), "# # . .\n# # . .\n");
    }

    #[test]
    fn display_reparses() {
        let g = case1();
        let lg = legend(&[
            ("B1", &[("b1", 1.0)]),
            ("B2", &[("b2", 1.0)]),
            ("B3", &[("b3", 1.0)]),
            ("S", &[("sply", 0.8)]),
            ("X", &[("obs", 1.0)]),
            ("O", &[("obs", 0.1)]),
        ]);
        assert_eq!(GridMap::parse(&g.to_string(), &lg).unwrap(), g);
    }
}
