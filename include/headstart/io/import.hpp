// A user's own fleet and jobs in: CSV files in a folder, or one JSON document, with either
// site geometry (planned by the motion planner) or a travel-time matrix of the user's own
// (from their routing engine), used as given. `headstart import`; the formats are in
// docs/formats.md ("Import"), an example folder in examples/import.
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>

#include "headstart/core/names.hpp"
#include "headstart/motion/planner.hpp"
#include "headstart/schedule/itinerary.hpp"
#include "headstart/world/instance.hpp"

namespace headstart {

inline constexpr const char* kImportFormat = "headstart-import";
inline constexpr int kImportFormatVersion = 1;

struct ImportOptions {
  std::string name;        ///< the instance's name (default: the folder's or file's stem)
  PlannerOptions planner;  ///< for geometry (no travel matrix given)
  /// CSV folders: plain numbers in time cells are in this unit; a clock time (HH:MM or
  /// HH:MM:SS) is a moment in a release or deadline cell and a length elsewhere.
  TimeUnit timeUnit = TimeUnit::Seconds;
  /// CSV folders: the clock time that is second 0 (HH:MM[:SS]); empty: the earliest clock
  /// time among the tasks' releases and deadlines (00:00 when none is a clock time).
  std::string timeOrigin;
  /// Accept tasks that can never be on time (InstanceData::bestEffort), for the on-time
  /// objective; `headstart import` does, and says which.
  bool bestEffort = false;
};

/// The import document (one JSON, kImportFormat) that the CSV files of a folder say:
/// agents.csv, tasks.csv, order.csv (optional), site.json (optional), travel.csv or
/// travel.TYPE.csv (optional: a matrix makes it a matrix import). Errors name the file, the
/// line and the column.
nlohmann::json csvFolderToImportDocument(const std::string& dir, const ImportOptions& options = {});

/// The instance an import document describes, validated, with travel: planned around the
/// site's obstacles, or the user's matrix in seconds. Errors name `source`, the field and
/// the value.
Instance importDocument(const nlohmann::json& document, const std::string& source,
                        const ImportOptions& options = {});

/// Moments as the import's clock shows them (HH:MM:SS from its origin), for the itinerary;
/// empty where the instance has no clock (not imported, or its origin is 00:00: numbers).
MomentText importedClockText(const Provenance& provenance);

/// The unit of an imported folder's plain numbers, for itinerary tables (seconds otherwise).
TableUnit importedTableUnit(const Provenance& provenance);

/// A folder of CSV files or a .json import document.
Instance importInstance(const std::string& path, const ImportOptions& options = {});

}  // namespace headstart
