#pragma once
// `talkinghead landmarks` and `fit --landmarks auto` as a function: loads a head (OBJ, glTF or
// GLB) and a generic face, proposes the head's 56 landmarks (calibrate/landmark_proposal.h) and
// lays them out in the shared landmarks JSON layout, each point with "confidence" and
// "method": "auto", followed by the 8 auxiliary points 12.1–12.8 computed from the head's
// bounding box as the fit computes them (calibrate/cage.h baseCagePoints; readers skip 12.x).
#include <filesystem>
#include <nlohmann/json.hpp>

#include "calibrate/landmark_proposal.h"

namespace face {

struct AutoLandmarks {
  calibrate::LandmarkProposal proposal;
  nlohmann::json json;  // the landmarks file
  double seconds = 0;   // the proposal alone (loading excluded)
};

// Throws th::InputError naming `head` for a file that cannot be read and "no face found: …"
// when the proposal refuses (nothing is written either way; the caller writes `json`).
AutoLandmarks proposeHeadLandmarks(const std::filesystem::path& head,
                                   const std::filesystem::path& generic,
                                   const calibrate::ProposalOptions& options = {});

// The report's summary of a proposal (frame, residuals, timings, the least confident points).
nlohmann::json proposalSummary(const AutoLandmarks& a);

}  // namespace face
