// Integer clusters of the GSSM state (gssm_builder.h): N_a = N_b + k relations compose along the
// union-find, a second relation inside one cluster is refused, and the builder ties the free arcs
// of a cluster with AmbiguityCombinationEdges that hold the difference in the solved graph.
#include <gss/graph/gssm_builder.h>

#include <gtest/gtest.h>

#include <gss/graph/edges.h>
#include <gss/graph/graph.h>
#include <gss/graph/optimizer.h>

using gss::graph::AmbiguityCombinationEdge;
using gss::graph::AmbiguityPriorEdge;
using gss::graph::AmbiguityVertex;
using gss::graph::GssmState;

namespace {
GssmState stateWithArcs(int n) {
  GssmState st;
  st.addArc(0.0);  // id 0: "no arc"
  for (int i = 0; i < n; ++i) st.addArc(0.0);
  return st;
}
int64_t difference(const GssmState& st, uint32_t a, uint32_t b) {
  int64_t oa = 0, ob = 0;
  EXPECT_EQ(st.clusterRoot(a, oa), st.clusterRoot(b, ob));
  return oa - ob;  // N_a - N_b
}
}  // namespace

TEST(GssmIntegerClusters, RelationsComposeThroughTheRoots) {
  GssmState st = stateWithArcs(6);
  EXPECT_FALSE(st.sameCluster(1, 2));
  ASSERT_TRUE(st.joinClusters(1, 2, 5));   // N1 = N2 + 5
  ASSERT_TRUE(st.joinClusters(3, 4, -2));  // N3 = N4 - 2
  ASSERT_TRUE(st.joinClusters(4, 1, 7));   // N4 = N1 + 7: joins both clusters
  EXPECT_EQ(difference(st, 1, 2), 5);
  EXPECT_EQ(difference(st, 3, 4), -2);
  EXPECT_EQ(difference(st, 4, 1), 7);
  EXPECT_EQ(difference(st, 3, 2), -2 + 7 + 5);
  EXPECT_EQ(difference(st, 2, 3), -(-2 + 7 + 5));
  EXPECT_FALSE(st.joinClusters(2, 3, 0)) << "a relation inside one cluster changes nothing";
  EXPECT_EQ(difference(st, 3, 2), 10);
  EXPECT_FALSE(st.sameCluster(5, 1));
  EXPECT_FALSE(st.sameCluster(6, 5));
}

TEST(GssmIntegerClusters, ALongChainIsCompressedWithItsOffsets) {
  // N_i = N_{i+1} + i joined as a chain 1 -> 2 -> ... -> n (each root hung under the next arc):
  // finds compress the paths (a second find takes one step) and every difference stays exact.
  const uint32_t n = 2000;
  GssmState st = stateWithArcs(int(n));
  for (uint32_t i = 1; i < n; ++i) ASSERT_TRUE(st.joinClusters(i, i + 1, int64_t(i)));
  int64_t o1 = 0;
  const uint32_t root = st.clusterRoot(1, o1);
  EXPECT_EQ(o1, int64_t(n - 1) * int64_t(n) / 2);  // N_1 - N_n = 1 + 2 + ... + (n - 1)
  for (uint32_t i = 1; i <= n; ++i) EXPECT_EQ(st.clusterParent[i], i == root ? i : root) << i;
  EXPECT_EQ(difference(st, 1, 2), 1);
  EXPECT_EQ(difference(st, 1000, 1001), 1000);
  EXPECT_EQ(difference(st, 10, 5), -(5 + 6 + 7 + 8 + 9));
  EXPECT_FALSE(st.joinClusters(7, 1500, 0));
}

TEST(GssmIntegerClusters, DifferenceEdgeHoldsTheIntegerInASolve) {
  // Two floats that disagree by 3.4 cycles, tied to differ by exactly 3: both move by the
  // weighted compromise and the difference is 3 to the constraint's precision.
  gss::graph::Graph g;
  auto* a = g.addVertex<AmbiguityVertex>(10.0);
  auto* b = g.addVertex<AmbiguityVertex>(6.0);
  g.addEdge<AmbiguityPriorEdge>(a, 10.2, 0.1);
  g.addEdge<AmbiguityPriorEdge>(b, 6.8, 0.1);
  g.addEdge<AmbiguityCombinationEdge>(std::vector<AmbiguityVertex*>{a, b}, std::vector<double>{1.0, -1.0}, 3.0, 1e-4);
  gss::graph::Optimizer opt(g, gss::graph::OptimizerOptions{});
  opt.optimize();
  EXPECT_NEAR(a->cycles() - b->cycles(), 3.0, 1e-5);
  EXPECT_NEAR(a->cycles() + b->cycles(), 10.2 + 6.8, 1e-5);  // equal weights: the mean is kept
}
