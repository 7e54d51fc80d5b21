#include "infermod/generate/generate_object.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <tuple>
#include <set>
#include <unordered_set>

#include "infermod/base/error.h"
#include "infermod/generate/articulation.h"
#include "infermod/generate/interchange.h"
#include "infermod/generate/patch_mapping.h"
#include "infermod/generate/petri_net.h"
#include "infermod/generate/repetition.h"
#include "infermod/sampling/area_weighted_sampling.h"
#include "infermod/sampling/repulsion_relaxation.h"
#include "infermod/spatial/kd_tree.h"

namespace infermod {

namespace {

constexpr double kPi = 3.14159265358979323846;

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

/// Color of a fitting: repetition iteration and interchange region (slot), packed.
std::int64_t color_key(std::int32_t rep, std::int32_t slot) {
  return (static_cast<std::int64_t>(rep + 1) << 20) | static_cast<std::int64_t>(slot + 1);
}
std::int64_t fit_key(std::int32_t node, std::int32_t rep, std::int32_t slot) {
  return (static_cast<std::int64_t>(node) << 40) | color_key(rep, slot);
}

AxisRegion region_at(const ResolvedAnnotations& ra, double t) {
  if (!ra.has_repeat) return AxisRegion::Head;
  return t < ra.repeat_min ? AxisRegion::Head : (t < ra.repeat_max ? AxisRegion::Repeat : AxisRegion::Tail);
}

/// The curve must leave room for the template's cross-section (radius r): at each joint the
/// inner side overlaps over r tan(theta/2) along both segments, and parts of the curve far
/// apart along it must stay 2r apart in space (closer ones are one bend: a U-turn of radius r
/// has arc length pi r).
void check_curve_fits(const Parameterization& c, double r) {
  const std::int32_t segs = c.segment_count();
  // Between two consecutive bending joints (or a joint and an end) the straight run must hold
  // the overlap both bends need; collinear vertices in between do not count as joints.
  std::vector<std::int32_t> stations{0};
  for (std::int32_t j = 1; j < segs; ++j)
    if (c.turn_angles[j] >= kJointAngle) stations.push_back(j);
  stations.push_back(segs);
  for (std::size_t k = 0; k + 1 < stations.size(); ++k) {
    const std::int32_t a = stations[k], b = stations[k + 1];
    const double len = c.arc[b] - c.arc[a];
    const double reach = r * (std::tan(0.5 * c.turn_angles[a]) + std::tan(0.5 * c.turn_angles[b]));
    INFERMOD_CHECK(reach <= len * (1 + 1e-9),
                   "the curve bends too tightly for the template: the straight run from point " << a << " to point " << b
                       << " has length " << len << " but the bends at its ends need " << reach
                       << " for the template's cross-section (radius " << r << "); use longer runs or gentler bends");
  }
  for (std::int32_t i = 0; i < segs; ++i)
    for (std::int32_t k = i + 2; k < segs; ++k) {
      if (c.arc[k] - c.arc[i + 1] <= kPi * r) continue;
      const double d = segment_distance(c.points.row(i).transpose(), c.points.row(i + 1).transpose(),
                                        c.points.row(k).transpose(), c.points.row(k + 1).transpose());
      INFERMOD_CHECK(d >= 2 * r * (1 - 1e-6), "the curve passes within " << d << " of itself (segments " << i << " and "
                                                  << k << "); the template's cross-section (radius " << r
                                                  << ") needs " << 2 * r << " there or the copies overlap");
    }
}

struct Classes {
  // class id: 0..2 = axis region of a sample outside every interchange part; 3 + g = part g
  // (global part index over all sets).
  std::vector<std::int32_t> part_base;  // first global part index of each set
  std::int32_t of(const SampleLabels& l, std::size_t i) const {
    if (l.set[i] >= 0) return 3 + part_base[l.set[i]] + l.part[i];
    return static_cast<std::int32_t>(l.region[i]);
  }
};

}  // namespace

void validate_generate_options(const GenerateOptions& o) {
  INFERMOD_CHECK(std::isfinite(o.node_spacing) && o.node_spacing >= 0, "generate: node_spacing must be >= 0");
  INFERMOD_CHECK(std::isfinite(o.sample_spacing) && o.sample_spacing >= 0, "generate: sample_spacing must be >= 0");
  INFERMOD_CHECK(o.relax_iterations >= 0 && o.relax_iterations <= 200, "generate: relax_iterations must be in 0..200");
  INFERMOD_CHECK(o.support_required >= 1, "generate: support_required must be >= 1");
  INFERMOD_CHECK(std::isfinite(o.strip_width) && o.strip_width >= 0, "generate: strip_width must be >= 0");
}

double default_curve_step(const Points& vertices, const Annotations& annotations) {
  INFERMOD_CHECK(vertices.rows() > 0, "template: the mesh is empty");
  const Eigen::Vector3f ext = vertices.colwise().maxCoeff() - vertices.colwise().minCoeff();
  int axis = annotations.axis;
  if (axis < 0) {
    axis = 0;
    for (int k = 1; k < 3; ++k)
      if (ext[k] > ext[axis]) axis = k;
  }
  const double cross = std::max(ext[(axis + 1) % 3], ext[(axis + 2) % 3]);
  return 3.0 * std::max(cross, 1e-6 * static_cast<double>(ext.maxCoeff()));
}

GenerateResult generate_object(const Points& vertices, const Faces& faces, const Annotations& annotations,
                               const Parameterization& curve, const GenerateOptions& o, Progress& progress) {
  validate_generate_options(o);
  const auto t_total = std::chrono::steady_clock::now();
  auto t_stage = t_total;
  GenerateResult res;
  progress.step(0.0, "generate: sampling the template");

  // --- Setup: annotations, samples, patches, graph (Ch. IV B.1) ---------------------------
  const ResolvedAnnotations ra = resolve_annotations(vertices, faces, annotations);
  const SurfaceMesh sm = build_surface_mesh(vertices, faces);
  const double diag = sm.diagonal;
  const double h = o.sample_spacing > 0 ? o.sample_spacing : diag / 50.0;
  const double delta = o.node_spacing > 0 ? o.node_spacing : diag / 10.0;
  res.sample_spacing = h;
  res.node_spacing = delta;
  res.axis = ra.axis;
  const double hex = std::sqrt(3.0) / 2.0;  // samples at spacing d in a hexagonal packing cover hex d^2 each
  const double dense_count = sm.total_area / (hex * h * h);
  INFERMOD_CHECK(dense_count <= 5e6, "generate: sample_spacing " << h << " would put " << dense_count
                                                                 << " samples on the template (limit 5 million)");
  SurfaceSamples dense = sample_area_weighted(sm, std::max<std::int32_t>(16, static_cast<std::int32_t>(std::ceil(dense_count))), o.seed);
  if (o.relax_iterations > 0) {
    RelaxationOptions ro;
    ro.iterations = o.relax_iterations;
    relax_samples(sm, dense, ro);
  }
  const auto node_target = std::max<std::int32_t>(8, static_cast<std::int32_t>(std::ceil(sm.total_area / (hex * delta * delta))));
  SurfaceSamples nodes = sample_area_weighted(sm, node_target, o.seed ^ 0x9e3779b97f4a7c15ull);
  {
    RelaxationOptions ro;
    ro.iterations = 10;
    relax_samples(sm, nodes, ro);
  }
  const std::size_t nd = static_cast<std::size_t>(dense.size());
  PointsD dense_normals(static_cast<Eigen::Index>(nd), 3);
  for (std::size_t i = 0; i < nd; ++i) dense_normals.row(static_cast<Eigen::Index>(i)) = sm.face_normals.row(dense.faces[i]);
  const SampleLabels dl = label_samples(ra, dense.positions, dense.faces);
  INFERMOD_CHECK(dl.anchor_count > 0, "template has no anchor samples: the annotations cover all of it; leave some "
                                      "of the template outside the repeat and interchange regions");
  Classes cls;
  std::int32_t parts_total = 0;
  for (const int pc : ra.part_counts) {
    cls.part_base.push_back(parts_total);
    parts_total += pc;
  }
  const std::int32_t class_count = 3 + parts_total;
  SampleLabels nl = label_samples(ra, nodes.positions, nodes.faces);
  // Every class of surface samples needs at least one node to own them: add the sample nearest
  // the class centroid as a node where a class got none (a thin region, a small part).
  {
    std::vector<Eigen::Vector3d> sum(class_count, Eigen::Vector3d::Zero());
    std::vector<std::int64_t> dn(class_count, 0), nn(class_count, 0);
    for (std::size_t i = 0; i < nd; ++i) {
      const auto c = cls.of(dl, i);
      sum[c] += dense.positions.row(static_cast<Eigen::Index>(i)).transpose();
      ++dn[c];
    }
    for (std::size_t i = 0; i < nl.region.size(); ++i) ++nn[cls.of(nl, i)];
    for (std::int32_t c = 0; c < class_count; ++c) {
      if (dn[c] == 0 || nn[c] > 0) continue;
      const Eigen::Vector3d centroid = sum[c] / static_cast<double>(dn[c]);
      std::size_t best = 0;
      double bd = 1e300;
      for (std::size_t i = 0; i < nd; ++i)
        if (cls.of(dl, i) == c) {
          const double d = (dense.positions.row(static_cast<Eigen::Index>(i)).transpose() - centroid).squaredNorm();
          if (d < bd) bd = d, best = i;
        }
      const Eigen::Index r = nodes.positions.rows();
      nodes.positions.conservativeResize(r + 1, 3);
      nodes.positions.row(r) = dense.positions.row(static_cast<Eigen::Index>(best));
      nodes.faces.push_back(dense.faces[best]);
    }
    nl = label_samples(ra, nodes.positions, nodes.faces);
  }
  for (std::int32_t s = 0; s < static_cast<std::int32_t>(ra.part_counts.size()); ++s)
    for (std::int32_t k = 0; k < ra.part_counts[s]; ++k) {
      bool any = false;
      for (std::size_t i = 0; i < nl.set.size() && !any; ++i) any = nl.set[i] == s && nl.part[i] == k;
      INFERMOD_CHECK(any, "annotations: part " << k << " of interchange set \"" << ra.set_names[s]
                                               << "\" got no samples; enlarge it or use a smaller sample_spacing");
    }
  const std::int32_t n_nodes = static_cast<std::int32_t>(nodes.positions.rows());
  // Ownership: each surface sample belongs to the nearest node of its own class.
  std::vector<Indices> owned(static_cast<std::size_t>(n_nodes));
  {
    std::vector<Indices> class_nodes(class_count);
    for (std::int32_t i = 0; i < n_nodes; ++i) class_nodes[cls.of(nl, static_cast<std::size_t>(i))].push_back(i);
    std::vector<std::unique_ptr<KdTree>> trees(class_count);
    for (std::int32_t c = 0; c < class_count; ++c) {
      if (class_nodes[c].empty()) continue;
      Points p(static_cast<Eigen::Index>(class_nodes[c].size()), 3);
      for (std::size_t k = 0; k < class_nodes[c].size(); ++k)
        p.row(static_cast<Eigen::Index>(k)) = nodes.positions.row(class_nodes[c][k]).cast<float>();
      trees[c] = std::make_unique<KdTree>(p);
    }
    for (std::size_t i = 0; i < nd; ++i) {
      const auto c = cls.of(dl, i);
      const Eigen::Vector3f q = dense.positions.row(static_cast<Eigen::Index>(i)).transpose().cast<float>();
      owned[class_nodes[c][trees[c]->knn(q, 1)[0]]].push_back(static_cast<std::int32_t>(i));
    }
  }
  // Neighbor graph: nodes whose support spheres (radius delta) overlap.
  std::vector<std::vector<std::int32_t>> adj(static_cast<std::size_t>(n_nodes));
  std::vector<std::array<std::int32_t, 2>> edges;
  {
    Points p = nodes.positions.cast<float>();
    const KdTree tree(p);
    for (std::int32_t i = 0; i < n_nodes; ++i) {
      const Indices nb = tree.radius(p.row(i).transpose(), static_cast<float>(2 * delta));
      for (const auto j : nb)
        if (j > i) edges.push_back({i, j});
    }
    std::sort(edges.begin(), edges.end());
    for (const auto& e : edges) {
      adj[e[0]].push_back(e[1]);
      adj[e[1]].push_back(e[0]);
    }
    for (auto& a : adj) std::sort(a.begin(), a.end());
  }
  const auto boundary = mark_boundary_edges(nl, edges);
  res.counts.nodes = n_nodes;
  res.counts.edges = static_cast<std::int32_t>(edges.size());
  res.counts.boundary_edges = static_cast<std::int32_t>(std::count(boundary.begin(), boundary.end(), 1));
  res.counts.anchor_nodes = nl.anchor_count;
  res.counts.annotated_nodes = n_nodes - nl.anchor_count;
  res.counts.template_samples = static_cast<std::int32_t>(nd);
  INFERMOD_CHECK(nl.anchor_count > 0, "template has no anchor samples: no patch lies outside the annotated regions; "
                                      "leave more of the template unannotated or use a smaller node_spacing");

  // --- Plan: repetition count, stretch, curve room ------------------------------------------
  const double head = ra.has_repeat ? ra.repeat_min - ra.axis_min : ra.axis_max - ra.axis_min;
  const double rep_len = ra.has_repeat ? ra.repeat_max - ra.repeat_min : 0.0;
  const double tail = ra.has_repeat ? ra.axis_max - ra.repeat_max : 0.0;
  const RepetitionPlan plan = plan_repetition(curve.length(), head, rep_len, tail);
  res.counts.repetitions = plan.count;
  res.stretch = plan.stretch;
  double radius = 0;
  for (std::size_t i = 0; i < nd; ++i)
    radius = std::max(radius, std::hypot(dense.positions(static_cast<Eigen::Index>(i), ra.axis_b) - ra.center.x(),
                                         dense.positions(static_cast<Eigen::Index>(i), ra.axis_c) - ra.center.y()));
  res.cross_section_radius = radius;
  check_curve_fits(curve, radius);
  res.counts.joints = std::max(0, curve.segment_count() - 1);
  AxisLayout layout;
  layout.axis = ra.axis;
  layout.axis_b = ra.axis_b;
  layout.axis_c = ra.axis_c;
  layout.axis_min = ra.axis_min;
  layout.center = ra.center;
  layout.stretch = plan.stretch;

  // Translation of a part's samples when placed in region `slot` of its set (Algorithm 9,
  // GetTransformParams: the offset between the two parts' rim centers).
  auto slot_translation = [&](std::int32_t node, std::int32_t slot) -> Eigen::Vector3d {
    if (slot < 0 || nl.set[node] < 0) return Eigen::Vector3d::Zero();
    const auto& c = ra.part_centers[nl.set[node]];
    return c[slot] - c[nl.part[node]];
  };
  auto placed_region = [&](std::int32_t node, std::int32_t slot) {
    return region_at(ra, nodes.positions(node, ra.axis) + slot_translation(node, slot)[ra.axis]);
  };
  std::vector<std::int32_t> all_reps;
  for (std::int32_t r = 0; r < plan.count; ++r) all_reps.push_back(r);
  auto reps_of = [&](AxisRegion region) {
    return region == AxisRegion::Repeat && plan.count > 0 ? all_reps : std::vector<std::int32_t>{-1};
  };

  // Needed fittings: every node outside the parts in each iteration of its region; for each
  // interchange region and iteration, the nodes of the part picked for it.
  std::vector<std::vector<std::pair<std::int32_t, std::int32_t>>> node_colors(static_cast<std::size_t>(n_nodes));
  std::unordered_set<std::int64_t> needed;
  for (std::int32_t i = 0; i < n_nodes; ++i)
    if (nl.set[i] < 0)
      for (const auto r : reps_of(nl.region[i])) node_colors[i].push_back({r, -1});
  for (std::int32_t s = 0; s < static_cast<std::int32_t>(ra.part_counts.size()); ++s)
    for (std::int32_t k = 0; k < ra.part_counts[s]; ++k)
      for (const auto r : reps_of(region_at(ra, ra.part_centers[s][k][ra.axis]))) {
        const auto c = interchange_choice(o.seed, s, k, r, ra.part_counts[s]);
        res.picks.push_back({s, k, r, c});
        for (std::int32_t i = 0; i < n_nodes; ++i)
          if (nl.set[i] == s && nl.part[i] == c) node_colors[i].push_back({r, k});
      }
  for (std::int32_t i = 0; i < n_nodes; ++i)
    for (const auto& [r, k] : node_colors[i]) needed.insert(fit_key(i, r, k));
  res.timings.sampling = seconds_since(t_stage);
  t_stage = std::chrono::steady_clock::now();

  // --- The colored Petri net of Fig. 40 ---------------------------------------------------
  PetriNet net;
  std::vector<std::int32_t> match(static_cast<std::size_t>(n_nodes)), ready(static_cast<std::size_t>(n_nodes)),
      weight(static_cast<std::size_t>(n_nodes));
  std::unordered_set<std::int64_t> fitted;
  std::map<std::int64_t, MappedPatch> patches;  // by fit key: the canonical order of the samples
  std::int32_t marked_first = -1;               // Algorithm 8: first repeat node entered
  std::set<std::tuple<std::int32_t, std::int32_t, std::int32_t>> started;  // Algorithm 9: (set, slot, rep) begun
  auto is_open = [&](std::int32_t node, const Token& t) {
    const auto k = fit_key(node, t.repetition, t.slot);
    return t.state != TokenState::Invalid && needed.count(k) && !fitted.count(k);
  };
  for (std::int32_t i = 0; i < n_nodes; ++i) {
    match[i] = net.add_place("match " + std::to_string(i));
    ready[i] = net.add_place("ready " + std::to_string(i));
  }
  auto fit = [&](std::int32_t i, const Token& t) {
    // Algorithm 6 for the node's samples, grouped by the axial region they land in.
    const Eigen::Vector3d tr = slot_translation(i, t.slot);
    std::map<int, Indices> by_region;
    for (const auto d : owned[i])
      by_region[static_cast<int>(region_at(ra, dense.positions(d, ra.axis) + tr[ra.axis]))].push_back(d);
    MappedPatch all;
    for (const auto& [reg, ids] : by_region) {
      PointsD p(static_cast<Eigen::Index>(ids.size()), 3), nrm(static_cast<Eigen::Index>(ids.size()), 3);
      for (std::size_t k = 0; k < ids.size(); ++k) {
        p.row(static_cast<Eigen::Index>(k)) = dense.positions.row(ids[k]);
        nrm.row(static_cast<Eigen::Index>(k)) = dense_normals.row(ids[k]);
      }
      append_patch(all, map_patch(curve, layout, p, nrm, tr, plan.offset(static_cast<AxisRegion>(reg), t.repetition)));
    }
    patches[fit_key(i, t.repetition, t.slot)] = std::move(all);
    fitted.insert(fit_key(i, t.repetition, t.slot));
  };
  for (std::int32_t i = 0; i < n_nodes; ++i) {
    weight[i] = std::max(1, std::min<int>(o.support_required, static_cast<int>(adj[i].size())));
    const auto key = [](const Token& t) { return color_key(t.repetition, t.slot); };
    // Validation: enough matching/trial tokens of one color, for a fitting still to be done.
    const auto v = net.add_transition("validate " + std::to_string(i), 0,
                                      [&, i](const PetriNet::Binding& b) { return is_open(i, b.front()); }, key);
    net.add_input(v, match[i], weight[i]);
    net.add_output(v, ready[i], [i](const PetriNet::Binding& b) {
      Token t = b.front();
      t.node = i;
      t.state = std::all_of(b.begin(), b.end(), [](const Token& x) { return x.state == TokenState::Match; })
                    ? TokenState::Match : TokenState::Trial;
      return std::optional<Token>(t);
    });
    // Fitting: fits the patch, then gives every neighbor a matching token (post-conditions).
    const auto f = net.add_transition("fit " + std::to_string(i), 1,
                                      [&, i](const PetriNet::Binding& b) { return is_open(i, b.front()); }, key,
                                      [&, i](const PetriNet::Binding& b) { fit(i, b.front()); });
    net.add_input(f, ready[i], 1);
    for (const auto j : adj[i]) {
      net.add_output(f, match[j], [&, i, j](const PetriNet::Binding& b) -> std::optional<Token> {
        Token t = b.front();
        t.from = i;
        t.node = j;
        t.state = TokenState::Match;
        t.crossing = TokenCrossing::None;
        const AxisRegion ri = placed_region(i, t.slot);
        const auto im = interchange_crossing(nl.set[i], nl.part[i], nl.set[j], nl.part[j], t);
        if (im == InterchangeMove::Drop) return std::nullopt;
        const AxisRegion rj = im == InterchangeMove::Enter ? nl.region[j] : placed_region(j, t.slot);
        const bool entering = ri == AxisRegion::Head && rj == AxisRegion::Repeat;
        const auto rm = repetition_crossing(plan, ri, rj, t);
        if (rm == RepetitionMove::Drop) return std::nullopt;
        if (rm == RepetitionMove::Redirect) {
          t.slot = -1;
          t.choice = -1;
          t.crossing = TokenCrossing::ExitRepeat;
        } else if (entering && marked_first < 0 && nl.set[j] < 0) {
          marked_first = j;
        }
        return t;
      });
    }
  }
  res.counts.places = net.place_count();
  res.counts.transitions = net.transition_count();

  // Fallback for the re-entry node when the region was never entered from the head side.
  std::int32_t first_repeat = -1;
  for (std::int32_t i = 0; i < n_nodes; ++i)
    if (nl.set[i] < 0 && nl.region[i] == AxisRegion::Repeat &&
        (first_repeat < 0 || nodes.positions(i, ra.axis) < nodes.positions(first_repeat, ra.axis)))
      first_repeat = i;

  // PerformPostFireCleanup: relocate redirected and entering tokens, drop spent ones.
  auto cleanup = [&]() {
    std::vector<Token> to_ready;
    for (std::int32_t i = 0; i < n_nodes; ++i) {
      auto& toks = net.mutable_tokens(match[i]);
      std::vector<Token> kept;
      for (Token t : toks) {
        if (t.crossing == TokenCrossing::ExitRepeat) {
          const std::int32_t target = marked_first >= 0 ? marked_first : first_repeat;
          if (target < 0) continue;
          t.crossing = TokenCrossing::None;
          t.node = target;
          if (is_open(target, t)) to_ready.push_back(t);
        } else if (t.crossing == TokenCrossing::EnterInterchange) {
          const std::int32_t s = nl.set[i], k = t.slot;
          if (!started.insert({s, k, t.repetition}).second) continue;  // part already started: discard
          const std::int32_t c = interchange_choice(o.seed, s, k, t.repetition, ra.part_counts[s]);
          // FindClosestNodeInRegion: the node of part c nearest to this node's place in part k.
          const Eigen::Vector3d want = nodes.positions.row(i).transpose() - ra.part_centers[s][k] + ra.part_centers[s][c];
          std::int32_t best = -1;
          double bd = 1e300;
          for (std::int32_t x = 0; x < n_nodes; ++x)
            if (nl.set[x] == s && nl.part[x] == c) {
              const double d = (nodes.positions.row(x).transpose() - want).squaredNorm();
              if (d < bd) bd = d, best = x;
            }
          t.crossing = TokenCrossing::None;
          t.choice = c;
          t.node = best;
          if (best >= 0 && is_open(best, t)) to_ready.push_back(t);
        } else if (is_open(i, t)) {
          kept.push_back(t);
        }
      }
      toks = std::move(kept);
      auto& rt = net.mutable_tokens(ready[i]);
      rt.erase(std::remove_if(rt.begin(), rt.end(), [&](const Token& t) { return !is_open(i, t); }), rt.end());
    }
    for (const Token& t : to_ready) net.put(ready[t.node], t);
  };

  // SearchNewPetriFitting: the open fitting with the most supporting tokens gets trial tokens.
  auto seed_trial = [&]() {
    std::int32_t best = -1, best_support = -1;
    std::pair<std::int32_t, std::int32_t> best_color{-1, -1};
    double best_t = 0;
    for (std::int32_t i = 0; i < n_nodes; ++i)
      for (const auto& [r, k] : node_colors[i]) {
        if (fitted.count(fit_key(i, r, k))) continue;
        std::int32_t support = 0;
        for (const Token& t : net.tokens(match[i]))
          if (t.repetition == r && t.slot == k && t.state != TokenState::Invalid) ++support;
        // Construction-space position along the axis: the open fitting nearest the curve's start wins ties.
        const double tt = nodes.positions(i, ra.axis) + slot_translation(i, k)[ra.axis] +
                          plan.offset(placed_region(i, k), r);
        const bool better = support > best_support || (support == best_support && tt < best_t);
        if (better) best = i, best_support = support, best_color = {r, k}, best_t = tt;
      }
    if (best < 0) return;
    Token t;
    t.state = TokenState::Trial;
    t.node = best;
    t.repetition = best_color.first;
    t.slot = best_color.second;
    t.choice = t.slot >= 0 ? nl.part[best] : -1;
    t.offset = plan.offset(placed_region(best, t.slot), t.repetition);
    if (t.slot >= 0) started.insert({nl.set[best], t.slot, t.repetition});
    for (std::int32_t k = best_support; k < weight[best]; ++k) net.put(match[best], t);
    ++res.counts.trial_seeds;
  };

  // --- Algorithm 5 ---------------------------------------------------------------------------
  // FindStartingNode: the anchor node with the least coordinate along the primary axis.
  std::int32_t start = -1;
  for (std::int32_t i = 0; i < n_nodes; ++i)
    if (!nl.annotated[i] && (start < 0 || nodes.positions(i, ra.axis) < nodes.positions(start, ra.axis))) start = i;
  {
    Token t;
    t.node = start;
    t.offset = plan.offset(nl.region[start], -1);
    net.put(ready[start], t);  // AddStartingTokenToNode: straight into the fit-ready place
  }
  const std::size_t limit = 4 * needed.size() + 100;
  std::size_t steps = 0;
  while (fitted.size() < needed.size()) {
    INFERMOD_CHECK(steps < limit, "generate: the fitting did not finish in " << limit << " Petri net steps ("
                                                                             << fitted.size() << " of " << needed.size() << " fitted)");
    const auto fired = net.step();
    ++steps;
    cleanup();
    if (fired.empty() && fitted.size() < needed.size()) seed_trial();
    if (steps % 16 == 0)
      progress.step(0.05 + 0.45 * static_cast<double>(fitted.size()) / static_cast<double>(needed.size()),
                    "generate: fitting patches");
  }
  res.counts.petri_steps = static_cast<std::int32_t>(steps);
  res.counts.fitted_patches = static_cast<std::int32_t>(fitted.size());
  MappedPatch placed;
  for (const auto& [k, p] : patches) append_patch(placed, p);
  res.counts.placed_samples = placed.positions.rows();
  res.timings.fitting = seconds_since(t_stage);
  t_stage = std::chrono::steady_clock::now();
  progress.step(0.5, "generate: articulation");

  // --- Articulation (Algorithm 7) --------------------------------------------------------------
  ArticulationOptions ao;
  ao.spacing = h;
  ao.strip_width = o.strip_width;
  const ArticulationResult art = articulate(curve, placed, ao);
  res.counts.removed_samples = static_cast<std::int64_t>(art.removed);
  res.counts.filler_samples = static_cast<std::int64_t>(art.filled);
  res.samples = art.positions.cast<float>();
  res.normals = art.normals.cast<float>();
  res.timings.articulation = seconds_since(t_stage);
  t_stage = std::chrono::steady_clock::now();

  // --- Solid -------------------------------------------------------------------------------------
  if (o.build_mesh) {
    progress.step(0.6, "generate: solid");
    MeshFromSamplesOptions mo = o.mesh;
    // The axial stretch spreads the samples along the curve: the voxel follows the wider spacing.
    if (mo.grid.voxel_size <= 0) mo.grid.voxel_size = static_cast<float>(1.5 * h * std::max(1.0, plan.stretch));
    res.solid = mesh_from_samples(res.samples, res.normals, mo, progress);
    res.mesh = res.solid.mesh;
  }
  res.timings.solid = seconds_since(t_stage);
  res.timings.total = seconds_since(t_total);
  progress.step(1.0, "generate: done");
  return res;
}

}  // namespace infermod
