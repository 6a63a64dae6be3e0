// Reading the BioTac_slide_20_50 recordings (../shared/data/biotac-slide, docs/tactile.md).
//
// One CSV per recording, `matM/matM_N_bio.csv` (material M, recording N), a header row and one
// row per 10 ms: timestamp (s), tdc, tac, pdc, pac1..pac22 (2.2 kHz within the row), ele1..ele19.
// Columns are found by their header names, so a file with its columns in another order reads
// the same; a missing column, a row with too few values, a value that is not a number or a
// timestamp that goes backwards is an error naming the file and the line.
#pragma once

#include <string>
#include <vector>

#include "engine/diagnostics.h"
#include "tactile/window.h"

namespace graspflow::tactile {

struct RecordingFile {
  std::string path;
  int material = 0;  ///< M of matM_N_bio.csv
  int trial = 0;     ///< N
};

/// One recording, whole.
Result<TactileWindow> read_biotac_csv(const std::string& path);

/// Every `matM/matM_N_bio.csv` under `dir`, sorted by material then recording; an error when
/// the folder is missing or holds none.
Result<std::vector<RecordingFile>> list_biotac_recordings(const std::string& dir);

/// The data set's name for material M (1..20), from its README; "material M" beyond.
std::string biotac_material_name(int material);
/// Whether material M is one of the five textiles (1, 2, 3, 6, 11).
bool biotac_is_textile(int material);

}  // namespace graspflow::tactile
