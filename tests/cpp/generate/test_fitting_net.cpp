// The net of Fig. 40 and the loop of Algorithm 5 on hand-made patch graphs, without geometry:
// every expectation below is counted by hand from the dissertation's rules (Ch. IV B.2, B.4,
// Algorithms 5, 8, 9), not copied from a run.
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>

#include "infermod/base/error.h"
#include "infermod/generate/fitting_net.h"
#include "infermod/generate/fitting_process.h"

namespace infermod {
namespace {

using R = AxisRegion;

/// A chain of nodes 0 - 1 - ... - n-1 at axial positions 0.5, 1.5, ... with the given regions.
FittingGraph chain(const std::vector<R>& regions) {
  FittingGraph g;
  const auto n = static_cast<std::int32_t>(regions.size());
  for (std::int32_t i = 0; i < n; ++i) {
    FittingNode node;
    node.region = regions[i];
    node.anchor = regions[i] != R::Repeat;
    node.axial = i + 0.5;
    g.nodes.push_back(node);
    std::vector<std::int32_t> nb;
    if (i > 0) nb.push_back(i - 1);
    if (i + 1 < n) nb.push_back(i + 1);
    g.adjacency.push_back(nb);
  }
  return g;
}

/// A repetition plan with k copies of a repeat region of length l (head and tail of length 1).
RepetitionPlan copies(int k, double l) {
  RepetitionPlan p;
  p.head = 1.0;
  p.repeat = l;
  p.tail = 1.0;
  p.count = k;
  return p;
}

/// The brief's chain, anchor / repeat region / anchor, with one interchange set of two parts
/// inside the repeat region, one node each:
///   0 head anchor - 1 repeat - 2 part 0 - 3 repeat - 4 part 1 - 5 repeat - 6 tail anchor.
/// A part placed in the other part's region lands where that part's node is.
FittingGraph chain_with_parts() {
  FittingGraph g = chain({R::Head, R::Repeat, R::Repeat, R::Repeat, R::Repeat, R::Repeat, R::Tail});
  for (const std::int32_t part : {0, 1}) {
    FittingNode& node = g.nodes[2 + 2 * part];
    node.set = 0;
    node.part = part;
    node.anchor = false;
    node.slots = {{2.5, R::Repeat}, {4.5, R::Repeat}};
    node.counterparts = {2, 4};
  }
  g.slot_regions = {{R::Repeat, R::Repeat}};
  return g;
}

std::string fitting_name(const Fitting& f) {
  return "(" + std::to_string(f.node) + ", " + std::to_string(f.repetition) + ", " + std::to_string(f.slot) + ")";
}

TEST(GenerateFittingNet, Fig40ElementsPerNode) {
  // Fig. 40 per node: a matching-status place, a fit-ready place, a validation transition
  // (match -> ready) and a fitting transition (ready -> every neighbor's match).
  const FittingNet fn = build_fitting_net(chain_with_parts(), copies(3, 5.0));
  const PetriNet& net = fn.net;
  ASSERT_EQ(fn.nodes.size(), 7u);
  EXPECT_EQ(net.place_count(), 14);
  EXPECT_EQ(net.transition_count(), 14);
  EXPECT_EQ(net.marking_size(), 0u);  // the net starts empty; Algorithm 5 adds the first token
  const std::vector<std::vector<std::int32_t>> neighbors = {{1}, {0, 2}, {1, 3}, {2, 4}, {3, 5}, {4, 6}, {5}};
  // Validation weight = min(support_required 2, degree): the chain's ends have one neighbor.
  const std::vector<int> support = {1, 2, 2, 2, 2, 2, 1};
  for (std::int32_t i = 0; i < 7; ++i) {
    SCOPED_TRACE("node " + std::to_string(i));
    const NodeElements& e = fn.nodes[i];
    EXPECT_EQ(net.place_name(e.match), "match " + std::to_string(i));
    EXPECT_EQ(net.place_name(e.ready), "ready " + std::to_string(i));
    EXPECT_EQ(net.transition_name(e.validate), "validate " + std::to_string(i));
    EXPECT_EQ(net.transition_name(e.fit), "fit " + std::to_string(i));
    EXPECT_EQ(fn.place_node[e.match], i);
    EXPECT_EQ(fn.place_node[e.ready], i);
    EXPECT_EQ(fn.transition_node[e.validate], i);
    EXPECT_EQ(fn.transition_node[e.fit], i);
    EXPECT_EQ(e.support, support[i]);
    const auto vin = net.inputs(e.validate), vout = net.outputs(e.validate);
    ASSERT_EQ(vin.size(), 1u);
    EXPECT_EQ(vin[0].place, e.match);
    EXPECT_EQ(vin[0].weight, support[i]);
    ASSERT_EQ(vout.size(), 1u);
    EXPECT_EQ(vout[0].place, e.ready);
    const auto fin = net.inputs(e.fit), fout = net.outputs(e.fit);
    ASSERT_EQ(fin.size(), 1u);
    EXPECT_EQ(fin[0].place, e.ready);
    EXPECT_EQ(fin[0].weight, 1);
    ASSERT_EQ(fout.size(), neighbors[i].size());
    for (std::size_t k = 0; k < fout.size(); ++k) EXPECT_EQ(fout[k].place, fn.nodes[neighbors[i][k]].match);
    // A fitting is recorded before a duplicate validation of its color is considered.
    EXPECT_GT(net.priority(e.fit), net.priority(e.validate));
  }
}

TEST(GenerateFittingNet, NeededFittingsAndPicksFollowRepetitionAndInterchange) {
  const int k = 3;
  const std::uint64_t seed = 7;
  FittingNetOptions o;
  o.seed = seed;
  const FittingNet fn = build_fitting_net(chain_with_parts(), copies(k, 5.0), o);
  // Anchors once, repeat nodes outside the parts once per copy, and each of the 2 interchange
  // regions once per copy, filled by the one node of the part picked for it: 1 + 3k + 2k + 1.
  EXPECT_EQ(fn.needed_count(), static_cast<std::size_t>(2 + 5 * k));
  EXPECT_EQ(fn.nodes[0].fittings, (std::vector<Fitting>{{0, -1, -1}}));
  EXPECT_EQ(fn.nodes[6].fittings, (std::vector<Fitting>{{6, -1, -1}}));
  for (const std::int32_t i : {1, 3, 5})
    EXPECT_EQ(fn.nodes[i].fittings, (std::vector<Fitting>{{i, 0, -1}, {i, 1, -1}, {i, 2, -1}}));
  // One pick per (region, copy), in that order; the region is filled by the picked part's node.
  ASSERT_EQ(fn.picks.size(), static_cast<std::size_t>(2 * k));
  std::vector<Fitting> part_fittings[2];
  for (std::int32_t slot = 0; slot < 2; ++slot)
    for (std::int32_t r = 0; r < k; ++r) {
      const InterchangePick& p = fn.picks[slot * k + r];
      EXPECT_EQ(p.set, 0);
      EXPECT_EQ(p.slot, slot);
      EXPECT_EQ(p.repetition, r);
      EXPECT_EQ(p.part, interchange_choice(seed, 0, slot, r, 2));
      part_fittings[p.part].push_back({2 + 2 * p.part, r, slot});
    }
  EXPECT_EQ(fn.nodes[2].fittings, part_fittings[0]);
  EXPECT_EQ(fn.nodes[4].fittings, part_fittings[1]);
  for (const auto& e : fn.nodes)
    for (const Fitting& f : e.fittings) EXPECT_TRUE(fn.is_needed(f)) << fitting_name(f);
  EXPECT_FALSE(fn.is_needed({1, -1, -1}));  // a repeat node is never fitted outside a copy
  EXPECT_FALSE(fn.is_needed({0, 0, -1}));   // an anchor is never fitted inside one
}

TEST(GenerateFittingNet, InitialMarkingIsOneMatchTokenAtTheFirstAnchor) {
  FittingGraph g = chain({R::Tail, R::Head, R::Repeat, R::Tail});
  g.nodes[0].axial = 3.9;  // FindStartingNode: least axial coordinate among the anchors -> node 1
  FittingNet fn = build_fitting_net(g, copies(2, 2.0));
  EXPECT_EQ(find_starting_node(g), 1);
  FittingProcess process(fn);
  process.start();
  EXPECT_EQ(fn.net.marking_size(), 1u);
  ASSERT_EQ(fn.net.tokens(fn.nodes[1].ready).size(), 1u);
  const Token& t = fn.net.tokens(fn.nodes[1].ready)[0];
  EXPECT_EQ(t.state, TokenState::Match);
  EXPECT_EQ(t.crossing, TokenCrossing::None);
  EXPECT_EQ(t.node, 1);
  EXPECT_EQ(t.repetition, -1);  // outside every repetition ...
  EXPECT_EQ(t.slot, -1);        // ... and every interchange region
  EXPECT_EQ(t.offset, 0.0);     // the head is laid at the curve's start

  FittingGraph all_annotated = chain({R::Repeat, R::Repeat});
  FittingNet none = build_fitting_net(all_annotated, copies(1, 2.0));
  FittingProcess no_start(none);
  EXPECT_THROW(no_start.start(), Error);
}

TEST(GenerateFittingNet, ChainWithTwoCopiesFitsStepByStep) {
  // 0 head - 1 repeat - 2 repeat - 3 tail, two copies. By hand (weights 1, 2, 2, 1):
  //  1 fit 0; node 1 gets a match token of copy 0 (head -> repeat: node 1 is the marked first)
  //  2 nothing fires (validate 1 needs 2 tokens): trial token at 1 (copy 0, support 1)
  //  3 validate 1   4 fit 1 (copy 0): node 2 gets copy 0 (node 0's token is spent)
  //  5 stuck: trial at 2 (copy 0, support 1 beats copy 1 of node 1 with 0)
  //  6 validate 2   7 fit 2 (copy 0): leaving towards the tail with another copy needed, the
  //    token is redirected to node 1 as copy 1, into its fit-ready place
  //  8 fit 1 (copy 1): node 2 gets copy 1 (towards the head only copy 0 passes)
  //  9 stuck: trial at 2 (copy 1)   10 validate 2   11 fit 2 (copy 1): the last copy passes
  //    to the tail with the counter invalidated   12 validate 3 (weight 1)   13 fit 3.
  FittingNet fn = build_fitting_net(chain({R::Head, R::Repeat, R::Repeat, R::Tail}), copies(2, 2.0));
  EXPECT_EQ(fn.needed_count(), 6u);
  FittingProcess process(fn);
  process.start();
  const std::map<int, Fitting> fit_at_step = {{1, {0, -1, -1}}, {4, {1, 0, -1}},  {7, {2, 0, -1}},
                                              {8, {1, 1, -1}},  {11, {2, 1, -1}}, {13, {3, -1, -1}}};
  for (int s = 1; s <= 13; ++s) {
    SCOPED_TRACE("step " + std::to_string(s));
    ASSERT_FALSE(process.finished());
    const std::vector<Fitting> done = process.step();
    const auto it = fit_at_step.find(s);
    if (it == fit_at_step.end()) {
      EXPECT_TRUE(done.empty());
    } else {
      EXPECT_EQ(done, std::vector<Fitting>{it->second});
    }
    if (s == 1) {
      EXPECT_EQ(fn.state->marked_first, 1);
      ASSERT_EQ(fn.net.tokens(fn.nodes[1].match).size(), 1u);
      const Token& t = fn.net.tokens(fn.nodes[1].match)[0];
      EXPECT_EQ(t.state, TokenState::Match);
      EXPECT_EQ(t.from, 0);
      EXPECT_EQ(t.repetition, 0);
    }
    if (s == 7) {  // the redirected token waits in node 1's fit-ready place as copy 1
      ASSERT_EQ(fn.net.tokens(fn.nodes[1].ready).size(), 1u);
      const Token& t = fn.net.tokens(fn.nodes[1].ready)[0];
      EXPECT_EQ(t.repetition, 1);
      EXPECT_EQ(t.offset, 2.0);  // one repeat length further along
      EXPECT_EQ(t.crossing, TokenCrossing::None);
    }
  }
  EXPECT_TRUE(process.finished());
  EXPECT_EQ(process.steps(), 13);
  EXPECT_EQ(process.trial_seeds(), 3);
}

TEST(GenerateFittingNet, FiringToTheEndFitsEveryNodeAndCopyOnce) {
  for (const int k : {1, 2, 3, 5})
    for (const std::uint64_t seed : {1u, 2u, 3u}) {
      SCOPED_TRACE("copies " + std::to_string(k) + ", seed " + std::to_string(seed));
      FittingNetOptions o;
      o.seed = seed;
      FittingNet fn = build_fitting_net(chain_with_parts(), copies(k, 5.0), o);
      std::vector<Fitting> seen;
      const FittingProcessResult run = run_fitting_process(fn, [&](const Fitting& f) { seen.push_back(f); });
      EXPECT_EQ(seen, run.fittings);
      EXPECT_EQ(run.fittings.size(), static_cast<std::size_t>(2 + 5 * k));
      const std::set<Fitting> distinct(run.fittings.begin(), run.fittings.end());
      EXPECT_EQ(distinct.size(), run.fittings.size());  // nothing fitted twice
      for (const auto& e : fn.nodes)
        for (const Fitting& f : e.fittings) EXPECT_EQ(distinct.count(f), 1u) << fitting_name(f);
      EXPECT_EQ(run.fittings.front(), (Fitting{0, -1, -1}));  // the start anchor first
      EXPECT_EQ(fn.fitted_count(), fn.needed_count());
    }
}

TEST(GenerateFittingNet, SupportIsCappedByDegreeAndBadGraphsThrow) {
  FittingNetOptions o;
  o.support_required = 3;
  const FittingNet fn = build_fitting_net(chain({R::Head, R::Head, R::Head}), {}, o);
  EXPECT_EQ(fn.nodes[0].support, 1);
  EXPECT_EQ(fn.nodes[1].support, 2);
  o.support_required = 1;
  EXPECT_EQ(build_fitting_net(chain({R::Head, R::Head, R::Head}), {}, o).nodes[1].support, 1);
  // Without a repeat region (count 0) every node is fitted once.
  EXPECT_EQ(fn.needed_count(), 3u);

  FittingGraph bad = chain({R::Head, R::Head});
  bad.adjacency[0] = {0};
  EXPECT_THROW(build_fitting_net(bad, {}), Error);  // self loop
  bad.adjacency.pop_back();
  EXPECT_THROW(build_fitting_net(bad, {}), Error);  // adjacency of the wrong size
  FittingGraph parts = chain_with_parts();
  parts.nodes[2].counterparts.pop_back();
  EXPECT_THROW(build_fitting_net(parts, {}), Error);  // a part node without a counterpart per part
  o.support_required = 0;
  EXPECT_THROW(build_fitting_net(chain({R::Head}), {}, o), Error);
}

}  // namespace
}  // namespace infermod
