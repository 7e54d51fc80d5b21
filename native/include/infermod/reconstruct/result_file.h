#pragma once
// A Reconstruct run as files: RESULT.json (docs/formats.md) and one closed mesh per object.
// The one writer every front-end uses; eval/result_json.h's read_result reads it back.
#include <string>

#include "infermod/eval/result_json.h"
#include "infermod/reconstruct/reconstruct_result.h"

namespace infermod {

/// The run as RESULT.json holds it; mesh names the objects' solid files (mesh_names), "" for
/// objects without one.
RecognitionResult result_file_contents(const ReconstructResult& result, const std::vector<std::string>& mesh_names);

/// The solid file name of object i: <i>_<template>.ply.
std::string solid_file_name(std::size_t i, const ReconstructedObject& object);

/// Writes each object's solid into folder (solid_file_name, binary PLY, cloud coordinates) and
/// RESULT.json to report (default folder/RESULT.json), creating both folders. Returns the
/// report's path.
std::string write_reconstruction(const ReconstructResult& result, const std::string& folder, const std::string& report = "");

}  // namespace infermod
