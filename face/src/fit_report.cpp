#include "face/fit_report.h"

#include <algorithm>

#include "face/measure_json.h"

namespace face {
namespace {

nlohmann::json cageJson(const calibrate::Cage& c) {
  nlohmann::json j = {{"vertices", c.V.rows()},
                      {"triangles", c.F.rows()},
                      {"scale", c.scale},
                      {"offset", c.offset},
                      {"ray_misses", c.rayMisses},
                      {"misses_recovered_in_cone", c.missesRecovered},
                      {"ear_vertices", c.earVertices},
                      {"folded_triangles", c.foldedTriangles},
                      {"folds_remaining", c.foldsRemaining},
                      {"base_triangles_facing_centroid", c.baseFoldedTriangles}};
  j["notes"] = c.notes;
  return j;
}

nlohmann::json qualityJson(const FitQuality& q) {
  const double h = q.headHeight;
  nlohmann::json j = measureJson(q.distance, h, "input head height, top of head to 2.1");
  j["b_to_a_split"] = splitJson(q.inputToFitted, h);
  j["b_to_a_split"]["note"] =
      "input samples by their closest fitted point: beyond_border = on the fitted face's open "
      "border (neck cut, mouth and eye openings), input past where the generic ends; behind = "
      "on the fitted skin's inner side (mouth interiors, backs of eyeballs, inner shells, and "
      "skin the fit lies just outside of); in_front = the rest";
  j["outer_skin"] = measureJson(q.outerSkin, h, "input head height, top of head to 2.1");
  j["outer_skin"]["note"] =
      "fitted outer skin only (the generic's parts and regions: no neck cap, mouth bag, "
      "nostril or socket interiors, eyeballs, teeth or tongue)";
  nlohmann::json parts = nlohmann::json::array();
  for (const PartCrossings& c : q.crossings)
    parts.push_back({{"part", c.name},
                     {"kind", kindName(c.kind)},
                     {"edges", c.edges},
                     {"edges_crossing_skin", c.crossing}});
  j["inner_parts"] = parts;
  j["inverted_triangles"] = q.invertedTriangles;
  j["landmark_max_percent_of_height"] = q.landmarkMaxPercentOfHeight;
  nlohmann::json points = nlohmann::json::array();
  for (const LandmarkError& e : q.landmarks)
    points.push_back({{"name", e.name},
                      {"vertex", e.vertex},
                      {"part", e.part},
                      {"error", e.distance},
                      {"percent_of_height", h > 0 ? 100 * e.distance / h : 0.0}});
  j["landmarks"] = points;
  const MaxSample& m = q.outerSkinMax;
  j["outer_skin"]["a_to_b"]["max_at"] = {
      {"point", {m.point.x(), m.point.y(), m.point.z()}},
      {"vertex", m.vertex},
      {"on_border", m.onBorder},
      {"nearest_landmark", m.nearestLandmark},
      {"landmark_distance_percent_of_height", h > 0 ? 100 * m.landmarkDistance / h : 0.0},
      {"note",
       "the largest fitted→input sample: its nearest outer-skin vertex (on_border: on the outer "
       "skin's open edge, e.g. the neck cut) and the nearest fitted feature point"}};
  if (q.neck.measured) {
    const calibrate::NeckMeasure& n = q.neck;
    const auto pc = [h](double d) { return h > 0 ? 100 * d / h : 0.0; };
    j["neck"] = {
        {"rim_vertices", n.rimVertices},
        {"rim_to_input_percent_of_height",
         {{"mean", pc(n.rimToInputMean)}, {"max", pc(n.rimToInputMax)}}},
        {"rim_to_cut_percent_of_height",
         {{"mean", pc(n.rimToCutMean)}, {"max", pc(n.rimToCutMax)}}},
        {"rim_above_cut_max_percent_of_height", pc(n.rimAboveCutMax)},
        {"cap_below_cut_max_percent_of_height", pc(n.capBelowCutMax)},
        {"note",
         "the outer skin's rim at the neck cap against the input's cut (its lowest open loop "
         "below the chin and that loop's best-fit plane): rim_to_input = rim vertex to its "
         "closest input point, rim_to_cut = to the loop, rim_above_cut = the rim's highest "
         "vertex above the plane (where the generic's neck ends along the input's), "
         "cap_below_cut = how far the cap hangs below the plane"}};
  }
  return j;
}
}  // namespace

double FitQuality::percentOfHeight(double d) const {
  return 100 * d / headHeight;
}

nlohmann::json FitReport::toJson() const {
  nlohmann::json out;
  out["generic"] = generic;
  out["input"] = input;
  out["landmarks"] = landmarks;
  out["topology"] = topology;
  out["texture"] = texture.toJson();
  out["input_ignored"] = {
      {"unreferenced_vertices", ignored.unreferencedVertices},
      {"far_components", ignored.farComponents},
      {"far_triangles", ignored.farTriangles},
      {"note",
       "vertices no triangle uses, and components with no vertex within half the landmarks' "
       "diagonal of their box, are left out of the fit and of the measurement"}};
  out["cache"] = {{"file", cacheFile}, {"used", bind.fromCache}, {"note", bind.cacheNote}};
  if (!bind.cacheWarning.empty()) out["cache"]["warning"] = bind.cacheWarning;
  if (!bind.fromCache && bind.harmonic.method == calibrate::HarmonicMethod::Boundary)
    out["harmonic"] = {{"method", "boundary"},
                       {"flux_faces", bind.harmonic.fluxUnknowns},
                       {"min_winding", bind.harmonic.minWinding},
                       {"cage_s", bind.cageSeconds},
                       {"solve_s", bind.harmonicSeconds}};
  else if (!bind.fromCache)
    out["harmonic"] = {{"method", "grid"},
                       {"grid", {bind.harmonic.nx, bind.harmonic.ny, bind.harmonic.nz}},
                       {"cell_size", bind.harmonic.cellSize},
                       {"unknowns", bind.harmonic.unknowns},
                       {"cut_links", bind.harmonic.cutLinks},
                       {"cut_fallbacks", bind.harmonic.cutFallbacks},
                       {"mvc_corners", bind.harmonic.mvcCorners},
                       {"factor_nonzeros", bind.harmonic.factorNonzeros},
                       {"cage_s", bind.cageSeconds},
                       {"solve_s", bind.harmonicSeconds}};
  out["options"] = {{"harmonic", calibrate::harmonicMethodName(options.harmonic.method)},
                    {"resolution", options.harmonic.resolution},
                    {"match_offset", options.matchOffset},
                    {"rescale", options.rescale == calibrate::Rescale::PerAxis   ? "per-axis"
                                : options.rescale == calibrate::Rescale::Uniform ? "uniform"
                                                                                 : "none"}};
  out["generic_cage"] = cageJson(genericCage);
  out["input_cage"] = cageJson(fit.inputCage);
  out["method"] = options.method == calibrate::FitMethod::Refined ? "refined" : "paper";
  if (options.method == calibrate::FitMethod::Refined) {
    nlohmann::json its = nlohmann::json::array();
    for (const calibrate::RefineIteration& it : fit.refineIterations)
      its.push_back({{"pairs", it.pairs},
                     {"mean_distance", it.meanDistance},
                     {"cage_motion", it.cageMotion}});
    out["refine"] = {{"iterations", its},
                     {"weights_per_vertex", options.refineWeightsPerVertex},
                     {"truncated_mass_max", fit.truncatedMass},
                     {"rigid_parts", fit.rigidParts}};
    nlohmann::json stages = nlohmann::json::object();
    for (const auto& [name, seconds] : fit.refineStages) stages[name] = seconds;
    out["refine"]["stage_seconds"] = stages;
    nlohmann::json seats = nlohmann::json::array();
    for (const calibrate::PartSeat& seat : fit.seats)
      seats.push_back({{"component", seat.label},
                       {"edges", seat.edges},
                       {"edges_crossing_skin_before", seat.crossingBefore},
                       {"edges_crossing_skin_after", seat.crossingAfter},
                       {"retreat", seat.retreat},
                       {"scale", seat.scale},
                       {"front_rays_open", seat.frontRaysOpen},
                       {"front_rays_blocked", seat.frontRaysBlocked}});
    out["refine"]["seat_parts"] = seats;
    if (fit.neck.rimVertices > 0)
      out["refine"]["neck"] = {{"rim_vertices", fit.neck.rimVertices},
                               {"cap_vertices", fit.neck.capVertices},
                               {"projected", fit.neck.projected},
                               {"clamped_to_cut", fit.neck.clamped},
                               {"pulled_back_for_folds", fit.neck.pulledBack},
                               {"rim_max_move_before", fit.neck.rimMaxBefore},
                               {"rim_max_left", fit.neck.rimMaxAfter},
                               {"seconds", fit.neck.seconds}};
    if (!fit.poseSeats.empty()) {
      nlohmann::json posed = nlohmann::json::array();
      for (const calibrate::PartSeat& seat : fit.poseSeats)
        posed.push_back({{"component", seat.label},
                         {"edges", seat.edges},
                         {"poses_crossing_before", seat.posesCrossingBefore},
                         {"poses_crossing_after", seat.posesCrossingAfter},
                         {"worst_edges_crossing_before", seat.crossingBefore},
                         {"worst_edges_crossing_after", seat.crossingAfter},
                         {"retreat", seat.retreat},
                         {"scale", seat.scale},
                         {"walls_pushed", seat.wallsPushed}});
      out["refine"]["seat_poses"] = posed;
    }
    out["refine"]["untangle"] = {{"inverted_before", fit.untangle.before},
                                 {"moves", fit.untangle.moves},
                                 {"inverted_after", fit.untangle.remaining}};
    const auto tightenJson = [](const calibrate::TightenResult& r) {
      return nlohmann::json{{"rounds", r.rounds},
                            {"untangle_moves", r.untangleMoves},
                            {"repair_vertices_pulled", r.repairPulled}};
    };
    out["refine"]["tighten"] = tightenJson(fit.tighten);
    out["refine"]["sample_tighten"] = tightenJson(fit.sampleTighten);
    if (options.repairFolds)
      out["refine"]["fold_repair"] = {
          {"new_inversions_before", fit.foldRepair.newInversions},
          {"rounds", fit.foldRepair.rounds},
          {"vertices_pulled", fit.foldRepair.verticesPulled},
          {"new_inversions_after", fit.foldRepair.remaining},
          {"untangle_rounds", fit.foldRepair.untangleRounds},
          {"inverted_after", fit.foldRepair.inverted},
          {"toward", fit.repairedTowardCage ? "refined cage" : "paper"}};
    if (options.slideToLandmarks) {
      const std::vector<double>& share = fit.slide.share;
      out["refine"]["landmark_slide"] = {
          {"attempts", fit.slide.attempts},
          {"passes", fit.slide.passes},
          {"untangle_rounds", fit.slide.untangleRounds},
          {"min_share", share.empty() ? 1.0 : *std::min_element(share.begin(), share.end())},
          {"max_landmark_error_before", fit.slide.maxErrorBefore},
          {"max_landmark_error_after", fit.slide.maxErrorAfter},
          {"parts_placed", fit.partsPlaced},
          {"seconds", fit.slide.seconds},
          {"tighten_rounds", fit.slideTighten.rounds},
          {"tighten_untangle_moves", fit.slideTighten.untangleMoves},
          {"tighten_repair_vertices_pulled", fit.slideTighten.repairPulled}};
    }
  }
  out["rescale_factor"] = {fit.rescaleFactor.x(), fit.rescaleFactor.y(), fit.rescaleFactor.z()};
  out["fapu"] = {{"IRISD0", fapu.IRISD0}, {"ES0", fapu.ES0}, {"ENS0", fapu.ENS0},
                 {"MNS0", fapu.MNS0},     {"MW0", fapu.MW0}, {"notes", fapuNotes}};
  nlohmann::json& t = out["timings_s"];
  for (const auto& [stage, seconds] : timings) t[stage] = seconds;
  if (quality) {
    out["quality"] = qualityJson(*quality);
    out["quality"]["note"] = "a_to_b = fitted → input, b_to_a = input → fitted";
  }
  if (qualityPaper) out["quality_paper"] = qualityJson(*qualityPaper);
  return out;
}

}  // namespace face
