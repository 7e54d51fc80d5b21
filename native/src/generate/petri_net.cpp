#include "infermod/generate/petri_net.h"

#include <algorithm>
#include <map>

#include "infermod/base/error.h"

namespace infermod {

namespace {
/// Upper bound on guard evaluations per transition and step: keeps a pathological guard from
/// stalling a step (the binding found, if any, is still the first in the documented order).
constexpr int kMaxGuardEvaluations = 4096;
}  // namespace

std::int32_t PetriNet::add_place(std::string name) {
  places_.push_back({std::move(name), {}});
  return static_cast<std::int32_t>(places_.size() - 1);
}

std::int32_t PetriNet::add_transition(std::string name, int priority, Guard guard, Key key, Action action) {
  transitions_.push_back({std::move(name), priority, std::move(guard), std::move(key), std::move(action), {}, {}});
  const auto id = static_cast<std::int32_t>(transitions_.size() - 1);
  order_.push_back(id);
  std::stable_sort(order_.begin(), order_.end(), [this](std::int32_t a, std::int32_t b) {
    return transitions_[a].priority > transitions_[b].priority;
  });
  return id;
}

void PetriNet::add_input(std::int32_t transition, std::int32_t place, int weight) {
  INFERMOD_CHECK(transition >= 0 && transition < transition_count(), "Petri net: no transition " << transition);
  INFERMOD_CHECK(place >= 0 && place < place_count(), "Petri net: no place " << place);
  INFERMOD_CHECK(weight >= 1, "Petri net: arc weight must be >= 1, got " << weight);
  transitions_[transition].inputs.push_back({place, weight, {}});
}

void PetriNet::add_output(std::int32_t transition, std::int32_t place, ArcExpression expression) {
  INFERMOD_CHECK(transition >= 0 && transition < transition_count(), "Petri net: no transition " << transition);
  INFERMOD_CHECK(place >= 0 && place < place_count(), "Petri net: no place " << place);
  transitions_[transition].outputs.push_back({place, 1, std::move(expression)});
}

void PetriNet::put(std::int32_t place, const Token& token) {
  INFERMOD_CHECK(place >= 0 && place < place_count(), "Petri net: no place " << place);
  places_[place].tokens.push_back(token);
}

const std::vector<Token>& PetriNet::tokens(std::int32_t place) const {
  INFERMOD_CHECK(place >= 0 && place < place_count(), "Petri net: no place " << place);
  return places_[place].tokens;
}

std::vector<Token>& PetriNet::mutable_tokens(std::int32_t place) {
  INFERMOD_CHECK(place >= 0 && place < place_count(), "Petri net: no place " << place);
  return places_[place].tokens;
}

const std::string& PetriNet::place_name(std::int32_t p) const { return places_.at(p).name; }
const std::string& PetriNet::transition_name(std::int32_t t) const { return transitions_.at(t).name; }

std::vector<PetriNet::ArcEnd> PetriNet::inputs(std::int32_t t) const {
  std::vector<ArcEnd> ends;
  for (const Arc& a : transitions_.at(t).inputs) ends.push_back({a.place, a.weight});
  return ends;
}
std::vector<PetriNet::ArcEnd> PetriNet::outputs(std::int32_t t) const {
  std::vector<ArcEnd> ends;
  for (const Arc& a : transitions_.at(t).outputs) ends.push_back({a.place, a.weight});
  return ends;
}
int PetriNet::priority(std::int32_t t) const { return transitions_.at(t).priority; }

std::size_t PetriNet::marking_size() const {
  std::size_t n = 0;
  for (const auto& p : places_) n += p.tokens.size();
  return n;
}

bool PetriNet::find_binding(const Transition& t, const std::vector<std::vector<char>>& taken, Binding& binding,
                            std::vector<std::vector<std::size_t>>& chosen) const {
  // Candidate keys: with a key function, every key present in the first input place, ascending.
  std::vector<std::int64_t> keys;
  if (t.key && !t.inputs.empty()) {
    const auto& first = places_[t.inputs[0].place].tokens;
    for (std::size_t i = 0; i < first.size(); ++i)
      if (!taken[t.inputs[0].place][i]) keys.push_back(t.key(first[i]));
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  } else {
    keys.push_back(0);
  }
  int evaluations = 0;
  for (const std::int64_t key : keys) {
    // Candidates per arc: untaken token indices with this key, oldest first. A place used by two
    // arcs must not give the same token twice: handled by the `used` marks below.
    std::vector<std::vector<std::size_t>> candidates(t.inputs.size());
    bool possible = true;
    for (std::size_t a = 0; a < t.inputs.size() && possible; ++a) {
      const auto& toks = places_[t.inputs[a].place].tokens;
      for (std::size_t i = 0; i < toks.size(); ++i)
        if (!taken[t.inputs[a].place][i] && (!t.key || t.key(toks[i]) == key)) candidates[a].push_back(i);
      possible = static_cast<int>(candidates[a].size()) >= t.inputs[a].weight;
    }
    if (!possible) continue;
    // Depth-first over (arc, k-th token of the arc), indices increasing within an arc:
    // lexicographic order of combinations, the oldest tokens first.
    chosen.assign(t.inputs.size(), {});
    std::map<std::pair<std::int32_t, std::size_t>, int> used;
    std::function<bool(std::size_t, std::size_t)> search = [&](std::size_t a, std::size_t from) -> bool {
      if (a == t.inputs.size()) {
        binding.clear();
        for (std::size_t b = 0; b < t.inputs.size(); ++b)
          for (const std::size_t i : chosen[b]) binding.push_back(places_[t.inputs[b].place].tokens[i]);
        ++evaluations;
        return !t.guard || t.guard(binding);
      }
      if (static_cast<int>(chosen[a].size()) == t.inputs[a].weight) return search(a + 1, 0);
      for (std::size_t c = from; c < candidates[a].size(); ++c) {
        if (evaluations >= kMaxGuardEvaluations) return false;
        const auto id = std::make_pair(t.inputs[a].place, candidates[a][c]);
        if (used[id]) continue;
        used[id] = 1;
        chosen[a].push_back(candidates[a][c]);
        if (search(a, c + 1)) return true;
        chosen[a].pop_back();
        used[id] = 0;
      }
      return false;
    };
    if (search(0, 0)) return true;
    if (evaluations >= kMaxGuardEvaluations) return false;
  }
  return false;
}

std::optional<PetriNet::Binding> PetriNet::enabled(std::int32_t transition) const {
  INFERMOD_CHECK(transition >= 0 && transition < transition_count(), "Petri net: no transition " << transition);
  std::vector<std::vector<char>> taken(places_.size());
  for (std::size_t p = 0; p < places_.size(); ++p) taken[p].assign(places_[p].tokens.size(), 0);
  Binding b;
  std::vector<std::vector<std::size_t>> chosen;
  if (find_binding(transitions_[transition], taken, b, chosen)) return b;
  return std::nullopt;
}

std::vector<PetriNet::Firing> PetriNet::step() {
  std::vector<std::vector<char>> taken(places_.size());
  for (std::size_t p = 0; p < places_.size(); ++p) taken[p].assign(places_[p].tokens.size(), 0);
  std::vector<Firing> fired;
  std::vector<std::pair<std::int32_t, Token>> produced;
  Binding binding;
  std::vector<std::vector<std::size_t>> chosen;
  for (const std::int32_t id : order_) {
    const Transition& t = transitions_[id];
    if (!find_binding(t, taken, binding, chosen)) continue;
    for (std::size_t a = 0; a < t.inputs.size(); ++a)
      for (const std::size_t i : chosen[a]) taken[t.inputs[a].place][i] = 1;
    if (t.action) t.action(binding);
    for (const Arc& out : t.outputs) {
      std::optional<Token> tok;
      if (out.expression) tok = out.expression(binding);
      else tok = binding.empty() ? Token{} : binding.front();
      if (tok) produced.emplace_back(out.place, *tok);
    }
    fired.push_back({id, binding});
  }
  // Remove consumed tokens (keeping the order of the rest), then add the produced ones.
  for (std::size_t p = 0; p < places_.size(); ++p) {
    auto& toks = places_[p].tokens;
    std::size_t w = 0;
    for (std::size_t i = 0; i < toks.size(); ++i)
      if (!taken[p][i]) toks[w++] = toks[i];
    toks.resize(w);
  }
  for (auto& [place, tok] : produced) places_[place].tokens.push_back(tok);
  return fired;
}

}  // namespace infermod
