#pragma once
/// \file
/// Loading SCXML state charts (W3C SCXML 1.0). A chart is validated while it
/// loads: elements and attributes that SCXML does not define, bad transition
/// targets, duplicate ids and missing or conflicting attributes are errors
/// with file:line. Elements and attributes in other namespaces (Qt Creator's
/// qt:editorinfo) are ignored.
///
/// A Chart is immutable once loaded and shared by every instance that runs
/// it (marq/chart/runtime.h). Thread safety: a loaded Chart may be read from
/// any thread. Allocation: loading allocates; nothing else does.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "marq/base/error.h"
#include "marq/chart/data_model.h"

namespace marq::chart {

namespace detail {
struct Model;
}

/// One problem found while loading.
struct Diagnostic {
    SourceLocation where;
    std::string message;
    /// "file:line: message"
    std::string text() const;
};

/// A chart that cannot be loaded; what() lists every diagnostic, one a line.
class LoadError : public Error {
public:
    explicit LoadError(std::vector<Diagnostic> diagnostics);
    const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

private:
    std::vector<Diagnostic> diagnostics_;
};

/// A loaded, validated chart.
class Chart {
public:
    /// The <scxml name> attribute, else the file's stem.
    const std::string& name() const;
    const std::string& file() const;
    /// "ecmascript" or "null".
    const std::string& dataModel() const;
    /// Every state id, in document order.
    std::vector<std::string> stateIds() const;
    /// Where the chart has an <invoke>, if anywhere (the game server refuses
    /// such charts: an invoked child is not saved with its parent).
    std::optional<SourceLocation> firstInvoke() const;

    /// The loaded form (the room's own; other rooms have no use for it).
    const detail::Model& model() const { return *model_; }
    const std::shared_ptr<const detail::Model>& shared() const { return model_; }
    explicit Chart(std::shared_ptr<const detail::Model> model) : model_(std::move(model)) {}

private:
    std::shared_ptr<const detail::Model> model_;
};

/// Loads and validates a chart file; files it names (<script src>, <data
/// src>, <invoke src>) are relative to its folder. Throws LoadError.
Chart loadChart(const std::filesystem::path& file);
/// The same from text; `file` names it in diagnostics and `folder` is where
/// relative sources are found.
Chart parseChart(std::string_view xml, const std::string& file,
                 const std::filesystem::path& folder);

}  // namespace marq::chart
