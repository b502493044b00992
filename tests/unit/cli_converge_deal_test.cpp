// Dealing the cases of `memdem converge` to MPI ranks by estimated cost (issue 13, section 3: 475f249 dealt
// them by index, so with 2 ranks and the cases ordered finest first rank 0 took every DEM case).
#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "compare/converge.h"

namespace memdem::compare {
namespace {

std::vector<double> loads(const std::vector<double>& costs, const std::vector<int>& rank, int n_ranks) {
  std::vector<double> l(static_cast<std::size_t>(n_ranks), 0.0);
  for (std::size_t i = 0; i < costs.size(); ++i) l.at(static_cast<std::size_t>(rank[i])) += costs[i];
  return l;
}

TEST(ConvergeDeal, ExpensiveDemCasesGoToDifferentRanks) {
  // The 475f249 order of a 4-level DEM + FEM study: finest first, DEM and FEM alternating; DEM cases cost
  // 100x the FEM's. Index dealing put 0, 2, 4, 6 (all DEM) on rank 0.
  const std::vector<double> costs{800, 8, 100, 1, 12, 0.2, 1.5, 0.03};
  const std::vector<int> rank = deal_by_cost(costs, 2);
  ASSERT_EQ(rank.size(), costs.size());
  EXPECT_NE(rank[0], rank[2]);  // the two most expensive cases on different ranks
  const std::vector<double> l = loads(costs, rank, 2);
  EXPECT_DOUBLE_EQ(*std::max_element(l.begin(), l.end()), 800.0);  // the optimum: the largest case alone
}

TEST(ConvergeDeal, LongestProcessingTimeFirstOntoTheLeastLoadedRank) {
  // Graham's example: {5, 5, 4, 4, 3, 3, 3} on 3 ranks; LPT gives loads 11, 8, 8 (the optimum is 9, 9, 9).
  // Given shuffled, so that the order of the costs, not of the indices, decides.
  const std::vector<double> costs{3, 5, 4, 3, 5, 4, 3};
  const std::vector<int> rank = deal_by_cost(costs, 3);
  // Sorted: 5 (1), 5 (4), 4 (2), 4 (5), 3 (0), 3 (3), 3 (6) onto ranks 0, 1, 2, 2, 0, 1, 0.
  const std::vector<int> expected{0, 0, 2, 1, 1, 2, 0};
  EXPECT_EQ(rank, expected);
  const std::vector<double> l = loads(costs, rank, 3);
  EXPECT_EQ(l, (std::vector<double>{11, 8, 8}));
}

TEST(ConvergeDeal, DeterministicWithTiesAndMoreRanksThanCases) {
  const std::vector<double> equal{1, 1, 1, 1};
  EXPECT_EQ(deal_by_cost(equal, 2), (std::vector<int>{0, 1, 0, 1}));  // ties: lower index, lower rank first
  EXPECT_EQ(deal_by_cost(equal, 2), deal_by_cost(equal, 2));
  EXPECT_EQ(deal_by_cost({3, 1}, 4), (std::vector<int>{0, 1}));
  EXPECT_EQ(deal_by_cost({3, 1, 2}, 1), (std::vector<int>{0, 0, 0}));
  EXPECT_TRUE(deal_by_cost({}, 2).empty());
  EXPECT_THROW(deal_by_cost({1}, 0), std::invalid_argument);
}

}  // namespace
}  // namespace memdem::compare
