//! `auto`'s ranking of the categories: every category's model matched to one common polygon
//! (Stria et al. 2014 name the category whose model fits with the lowest energy), the categories
//! taken in increasing energy of their best valid mapping, each model's search going only as
//! far as the ranking needs.
//!
//! Each model's search ([`MappingSearch`]) yields its valid mappings in increasing energy and can
//! stop at an energy bound and go on later. The next category in the ranking is the one with
//! the lowest energy found so far once every other model's search has passed that energy: a
//! model whose condition rejects its best mappings (a shirt's sleeve condition on a pair of
//! pants) is searched only up to the energy of the category that ranks first, instead of until
//! its own best valid mapping, which can lie tens of thousands of mappings deeper. The order is
//! that of searching every model to the end and sorting by energy (ties by the order the
//! categories are given in).
//!
//! Cost: that of the searches up to the energy of the last category taken, and no more.

use garment::Category;

use crate::model_matching::{MappingSearch, MatchError, SearchLimits};
use crate::polygon_approximation::Point;
use crate::polygonal_model::{AngleDistribution, inner_angles, mapping_satisfies_condition};

/// A category's place in the ranking: its energy on the common polygon.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RankedCategory {
    pub category: Category,
    /// Eq. 5 energy of the category's best valid mapping on the common polygon.
    pub energy: f64,
}

/// What is known of one category's best valid mapping.
#[derive(Debug)]
enum Standing {
    /// Its search is under way: every valid mapping left has at least the energy searched to.
    Searching(MappingSearch),
    /// Found, with this energy; `taken` once the ranking has yielded it.
    Found { energy: f64, taken: bool },
    /// No valid mapping (none exists, or the search's limits stopped it).
    Failed(MatchError),
}

/// The categories in increasing energy on one polygon, computed as they are asked for.
#[derive(Debug)]
pub struct CategoryRanking<'a> {
    polygon: &'a [Point],
    categories: Vec<Category>,
    standings: Vec<Standing>,
}

impl<'a> CategoryRanking<'a> {
    /// The ranking of `categories` on `polygon`, each matched with the vertex distributions
    /// `vertices_of` gives it and its model's condition ([`mapping_satisfies_condition`]).
    pub fn new(
        categories: &[Category],
        polygon: &'a [Point],
        vertices_of: impl Fn(Category) -> Vec<AngleDistribution>,
    ) -> Self {
        let angles = inner_angles(polygon);
        let standings = categories
            .iter()
            .map(
                |&c| match MappingSearch::new(&angles, &vertices_of(c), SearchLimits::DEFAULT) {
                    Ok(search) => Standing::Searching(search),
                    Err(e) => Standing::Failed(e),
                },
            )
            .collect();
        Self {
            polygon,
            categories: categories.to_vec(),
            standings,
        }
    }

    /// The lowest-energy category not yet taken, or `None` when every category is taken or
    /// has no valid mapping.
    pub fn next_category(&mut self) -> Option<RankedCategory> {
        // The search with the lowest bound goes on, up to the next lowest bound or the lowest
        // energy found and not taken, until no search can reach below that energy: the searches
        // together pop their mappings in increasing energy, as one search over every model.
        loop {
            let found = self.lowest_untaken().map_or(f64::INFINITY, |(_, e)| e);
            let mut bounds = (self.standings.iter().enumerate()).filter_map(|(k, s)| match s {
                // A search stopped by its limits has no bound: it fails when it goes on.
                Standing::Searching(search) => {
                    Some((k, search.lower_bound().unwrap_or(f64::NEG_INFINITY)))
                }
                _ => None,
            });
            let lowest = bounds.next().map(|first| {
                bounds.fold((first, f64::INFINITY), |(low, second), b| {
                    if b.1 < low.1 {
                        (b, low.1)
                    } else {
                        (low, second.min(b.1))
                    }
                })
            });
            let Some(((k, bound), second)) = lowest.filter(|&((_, bound), _)| bound <= found)
            else {
                break;
            };
            debug_assert!(bound <= second.min(found));
            let category = self.categories[k];
            let polygon = self.polygon;
            let Standing::Searching(search) = &mut self.standings[k] else {
                unreachable!("a bound comes from a search under way");
            };
            let accept = |points: &[usize]| mapping_satisfies_condition(category, polygon, points);
            match search.next_accepted(accept, second.min(found)) {
                Ok(Some(m)) => {
                    self.standings[k] = Standing::Found {
                        energy: m.energy,
                        taken: false,
                    }
                }
                Ok(None) => {}
                Err(e) => self.standings[k] = Standing::Failed(e),
            }
        }
        let (k, energy) = self.lowest_untaken()?;
        self.standings[k] = Standing::Found {
            energy,
            taken: true,
        };
        Some(RankedCategory {
            category: self.categories[k],
            energy,
        })
    }

    /// Every category whose energy is known, lowest first (ties in the given order).
    pub fn ranked(&self) -> Vec<RankedCategory> {
        let mut ranked: Vec<RankedCategory> = (self.standings.iter().zip(&self.categories))
            .filter_map(|(s, &category)| match *s {
                Standing::Found { energy, .. } => Some(RankedCategory { category, energy }),
                _ => None,
            })
            .collect();
        ranked.sort_by(|a, b| a.energy.total_cmp(&b.energy));
        ranked
    }

    /// The first category, in the given order, found to have no valid mapping, with why.
    pub fn first_failure(&self) -> Option<(Category, MatchError)> {
        (self.standings.iter().zip(&self.categories)).find_map(|(s, &c)| match s {
            Standing::Failed(e) => Some((c, e.clone())),
            _ => None,
        })
    }

    /// The found, untaken category of the lowest energy (the first in the given order among
    /// equals), as (index, energy).
    fn lowest_untaken(&self) -> Option<(usize, f64)> {
        (self.standings.iter().enumerate())
            .filter_map(|(k, s)| match *s {
                Standing::Found {
                    energy,
                    taken: false,
                } => Some((k, energy)),
                _ => None,
            })
            .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Model;
    use crate::model_matching::match_model;
    use crate::polygonal_model::vertex_classes;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A random star-shaped polygon around (200, 200), clockwise on the screen (y down).
    fn random_polygon(rng: &mut ChaCha8Rng, n: usize) -> Vec<Point> {
        let mut angles: Vec<f64> = (0..n)
            .map(|_| rng.random_range(0.0..std::f64::consts::TAU))
            .collect();
        angles.sort_by(f64::total_cmp);
        angles
            .iter()
            .map(|&a| {
                let r = rng.random_range(60.0..160.0);
                [200.0 + r * a.cos(), 200.0 + r * a.sin()]
            })
            .collect()
    }

    fn vertices_of(model: &Model) -> impl Fn(Category) -> Vec<AngleDistribution> + '_ {
        |c| {
            let angles = &model.garment(c).angles;
            vertex_classes(c)
                .iter()
                .map(|&k| angles[k].widened_to(30f64.to_radians()))
                .collect()
        }
    }

    /// Every category searched to its end and sorted by energy, as `auto` ranked them before
    /// the searches stopped early.
    fn searched_to_the_end(model: &Model, polygon: &[Point]) -> Vec<RankedCategory> {
        let angles = inner_angles(polygon);
        let mut ranked: Vec<RankedCategory> = Category::ALL
            .iter()
            .filter_map(|&c| {
                match_model(&angles, &vertices_of(model)(c), |points| {
                    mapping_satisfies_condition(c, polygon, points)
                })
                .ok()
                .map(|m| RankedCategory {
                    category: c,
                    energy: m.energy,
                })
            })
            .collect();
        ranked.sort_by(|a, b| a.energy.total_cmp(&b.energy));
        ranked
    }

    #[test]
    fn takes_the_categories_in_the_order_of_searching_every_model_to_the_end() {
        let model = Model::default();
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        for trial in 0..60 {
            let n = rng.random_range(10..=22);
            let polygon = random_polygon(&mut rng, n);
            let expected = searched_to_the_end(&model, &polygon);
            let mut ranking = CategoryRanking::new(&Category::ALL, &polygon, vertices_of(&model));
            let taken: Vec<RankedCategory> =
                std::iter::from_fn(|| ranking.next_category()).collect();
            assert_eq!(taken, expected, "trial {trial}, {n} points");
            assert_eq!(ranking.ranked(), expected, "trial {trial}");
        }
    }

    #[test]
    fn the_first_category_leaves_the_other_searches_short_of_their_end() {
        // Taking only the first category knows the energies at most up to its own: every other
        // category known then has an energy no lower, and the rest are found later.
        let model = Model::default();
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let mut unknown_after_first = 0;
        for _ in 0..40 {
            let polygon = random_polygon(&mut rng, 18);
            let expected = searched_to_the_end(&model, &polygon);
            let mut ranking = CategoryRanking::new(&Category::ALL, &polygon, vertices_of(&model));
            let Some(first) = ranking.next_category() else {
                assert!(expected.is_empty());
                continue;
            };
            assert_eq!(first, expected[0]);
            let known = ranking.ranked();
            assert!(known.iter().all(|r| r.energy >= first.energy));
            unknown_after_first += expected.len() - known.len();
        }
        assert!(unknown_after_first > 0, "no search ever stopped short");
    }

    #[test]
    fn a_polygon_with_fewer_points_than_a_model_fails_that_category_only() {
        let model = Model::default();
        // Five points: a towel (4 vertices) fits, pants (7) and shirts (10) cannot.
        let polygon = vec![
            [100.0, 100.0],
            [300.0, 100.0],
            [300.0, 300.0],
            [200.0, 320.0],
            [100.0, 300.0],
        ];
        let mut ranking = CategoryRanking::new(&Category::ALL, &polygon, vertices_of(&model));
        assert_eq!(
            ranking.next_category().map(|r| r.category),
            Some(Category::Towel)
        );
        assert_eq!(ranking.next_category(), None);
        assert!(matches!(
            ranking.first_failure(),
            Some((Category::Pants, MatchError::TooFewPoints { points: 5, .. }))
        ));
    }
}
