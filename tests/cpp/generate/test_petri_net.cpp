// The colored Petri net engine on App. C's examples (Figs. 68, 69) and on conflict, weight and
// color rules.
#include <gtest/gtest.h>

#include "infermod/base/error.h"
#include "infermod/generate/petri_net.h"

namespace infermod {
namespace {

Token valued(std::int64_t v) {
  Token t;
  t.value = v;
  return t;
}

// Fig. 68: user name + password -> validate -> access granted.
TEST(PetriNet, Fig68UserValidationFiresOnlyWithBothInputs) {
  PetriNet net;
  const auto user = net.add_place("user name"), pass = net.add_place("password"), access = net.add_place("access");
  const auto validate = net.add_transition("validate");
  net.add_input(validate, user);
  net.add_input(validate, pass);
  net.add_output(validate, access);
  net.put(user, valued(7));
  EXPECT_FALSE(net.enabled(validate));
  EXPECT_TRUE(net.step().empty());
  EXPECT_EQ(net.tokens(user).size(), 1u);
  net.put(pass, valued(7));
  ASSERT_TRUE(net.enabled(validate));
  const auto fired = net.step();
  ASSERT_EQ(fired.size(), 1u);
  EXPECT_EQ(fired[0].transition, validate);
  EXPECT_TRUE(net.tokens(user).empty());
  EXPECT_TRUE(net.tokens(pass).empty());
  ASSERT_EQ(net.tokens(access).size(), 1u);
  EXPECT_EQ(net.tokens(access)[0].value, 7);
  EXPECT_TRUE(net.step().empty());  // nothing left to fire
}

// Colored version of Fig. 68: the guard checks that the password token matches the user.
TEST(PetriNet, GuardOnColorsPicksTheMatchingPair) {
  PetriNet net;
  const auto user = net.add_place("user"), pass = net.add_place("password"), access = net.add_place("access");
  const auto t = net.add_transition("validate", 0, [](const PetriNet::Binding& b) { return b[0].value == b[1].value; });
  net.add_input(t, user);
  net.add_input(t, pass);
  net.add_output(t, access);
  net.put(user, valued(1));
  net.put(pass, valued(2));
  EXPECT_TRUE(net.step().empty());  // wrong password: no firing
  net.put(pass, valued(1));
  ASSERT_EQ(net.step().size(), 1u);
  EXPECT_EQ(net.tokens(access)[0].value, 1);
  ASSERT_EQ(net.tokens(pass).size(), 1u);
  EXPECT_EQ(net.tokens(pass)[0].value, 2);  // the wrong one stays
}

// Fig. 69: tokens pass one place per step; the join waits until both of its inputs hold a token.
TEST(PetriNet, Fig69TokenPassingStepByStep) {
  PetriNet net;
  const auto a = net.add_place("a"), b = net.add_place("b"), c = net.add_place("c"), d = net.add_place("d"),
             e = net.add_place("e");
  const auto t1 = net.add_transition("t1"), t2 = net.add_transition("t2"), t3 = net.add_transition("t3");
  net.add_input(t1, a);
  net.add_output(t1, b);
  net.add_input(t2, b);
  net.add_output(t2, c);
  net.add_input(t3, c);  // join: c and d
  net.add_input(t3, d);
  net.add_output(t3, e);
  net.put(a, {});
  net.put(d, {});
  auto marking = [&] {
    std::vector<std::size_t> m;
    for (auto p : {a, b, c, d, e}) m.push_back(net.tokens(p).size());
    return m;
  };
  EXPECT_EQ(marking(), (std::vector<std::size_t>{1, 0, 0, 1, 0}));
  net.step();
  EXPECT_EQ(marking(), (std::vector<std::size_t>{0, 1, 0, 1, 0}));  // d waits
  net.step();
  EXPECT_EQ(marking(), (std::vector<std::size_t>{0, 0, 1, 1, 0}));
  net.step();
  EXPECT_EQ(marking(), (std::vector<std::size_t>{0, 0, 0, 0, 1}));
  EXPECT_TRUE(net.step().empty());
}

TEST(PetriNet, AllEnabledTransitionsFireInOneStep) {
  PetriNet net;
  const auto p = net.add_place("p"), q = net.add_place("q"), r = net.add_place("r"), s = net.add_place("s");
  const auto t1 = net.add_transition("t1"), t2 = net.add_transition("t2");
  net.add_input(t1, p);
  net.add_output(t1, r);
  net.add_input(t2, q);
  net.add_output(t2, s);
  net.put(p, {});
  net.put(q, {});
  EXPECT_EQ(net.step().size(), 2u);
  EXPECT_EQ(net.tokens(r).size(), 1u);
  EXPECT_EQ(net.tokens(s).size(), 1u);
}

TEST(PetriNet, ConflictResolvedByPriorityThenId) {
  for (const int hi : {0, 1}) {
    PetriNet net;
    const auto p = net.add_place("shared"), x = net.add_place("x"), y = net.add_place("y");
    const auto tx = net.add_transition("tx", hi == 0 ? 5 : 0), ty = net.add_transition("ty", hi == 1 ? 5 : 0);
    net.add_input(tx, p);
    net.add_output(tx, x);
    net.add_input(ty, p);
    net.add_output(ty, y);
    net.put(p, {});
    const auto fired = net.step();
    ASSERT_EQ(fired.size(), 1u);  // the two are in conflict: only one fires
    EXPECT_EQ(fired[0].transition, hi == 0 ? tx : ty);
    EXPECT_EQ(net.tokens(hi == 0 ? x : y).size(), 1u);
  }
  // Equal priority: the lower id wins, every time.
  PetriNet net;
  const auto p = net.add_place("shared"), x = net.add_place("x"), y = net.add_place("y");
  const auto tx = net.add_transition("tx"), ty = net.add_transition("ty");
  net.add_input(tx, p);
  net.add_output(tx, x);
  net.add_input(ty, p);
  net.add_output(ty, y);
  net.put(p, {});
  net.put(p, {});
  const auto fired = net.step();  // two tokens: both fire, one token each
  EXPECT_EQ(fired.size(), 2u);
  net.put(p, {});
  const auto again = net.step();
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].transition, tx);
}

TEST(PetriNet, ArcWeightAndColorKey) {
  PetriNet net;
  const auto p = net.add_place("p"), out = net.add_place("out");
  const auto t = net.add_transition("t", 0, {}, [](const Token& tok) { return tok.repetition; });
  net.add_input(t, p, 2);
  net.add_output(t, out, [](const PetriNet::Binding& b) {
    Token r = b[0];
    r.value = static_cast<std::int64_t>(b.size());
    return std::optional<Token>(r);
  });
  Token a;
  a.repetition = 3;
  Token b;
  b.repetition = 1;
  net.put(p, a);
  net.put(p, b);
  EXPECT_TRUE(net.step().empty());  // two tokens, but of different colors
  net.put(p, a);
  ASSERT_EQ(net.step().size(), 1u);
  ASSERT_EQ(net.tokens(out).size(), 1u);
  EXPECT_EQ(net.tokens(out)[0].repetition, 3);
  EXPECT_EQ(net.tokens(out)[0].value, 2);
  ASSERT_EQ(net.tokens(p).size(), 1u);
  EXPECT_EQ(net.tokens(p)[0].repetition, 1);
}

TEST(PetriNet, ActionRunsOncePerFiringAndExpressionsCanDrop) {
  PetriNet net;
  const auto p = net.add_place("p"), keep = net.add_place("keep");
  int calls = 0;
  const auto t = net.add_transition("t", 0, {}, {}, [&](const PetriNet::Binding&) { ++calls; });
  net.add_input(t, p);
  net.add_output(t, keep, [](const PetriNet::Binding& b) -> std::optional<Token> {
    if (b[0].value % 2) return std::nullopt;
    return b[0];
  });
  net.put(p, valued(1));
  net.step();
  net.put(p, valued(2));
  net.step();
  EXPECT_EQ(calls, 2);
  ASSERT_EQ(net.tokens(keep).size(), 1u);
  EXPECT_EQ(net.tokens(keep)[0].value, 2);
}

TEST(PetriNet, BadIdsAndWeightsThrow) {
  PetriNet net;
  const auto p = net.add_place("p");
  const auto t = net.add_transition("t");
  EXPECT_THROW(net.add_input(t, p + 1), Error);
  EXPECT_THROW(net.add_input(t + 1, p), Error);
  EXPECT_THROW(net.add_input(t, p, 0), Error);
  EXPECT_THROW(net.put(5, {}), Error);
}

}  // namespace
}  // namespace infermod
