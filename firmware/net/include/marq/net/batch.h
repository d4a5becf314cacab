#pragma once
/// \file
/// Batches: operations executed in order as one unit. The batch stops at the
/// first operation that does not return Ok and then undoes the ones before it,
/// so either all of them apply or none does ("subsequent operations are only
/// executed if previous ones were positively evaluated", thesis 5.3).
///
/// Rollback restores a copy of the document taken before the batch, made only
/// when an operation other than the last one may modify (a failed operation
/// changes nothing itself). docs/state.md has the measurements behind choosing
/// a copy over an undo log.

#include <cstddef>
#include <functional>
#include <span>
#include <vector>

#include "marq/net/operation.h"
#include "marq/net/state_document.h"

namespace marq::net {

struct BatchResult {
    /// Ok, or the status of the failed operation.
    Status status = Status::Ok;
    /// Index of the failed operation; the batch's size when all succeeded.
    std::size_t failedIndex = 0;
    /// One result per executed operation, the failed one last.
    std::vector<Result> results;

    bool ok() const { return status == Status::Ok; }
};

/// How one operation runs; StateStore passes one that also knows scripts.
using OperationRunner = std::function<Result(StateDocument&, const Operation&)>;

/// Executes `ops` on `doc` all-or-nothing. Without `run`, StateDocument::apply.
/// `mayModify(op)` tells whether an operation can change the document (default
/// isModifying(op.kind), which is false for scripts: pass your own when a
/// runner executes modifying scripts).
BatchResult executeBatch(StateDocument& doc, std::span<const Operation> ops,
                         const OperationRunner& run = {},
                         const std::function<bool(const Operation&)>& mayModify = {});

}  // namespace marq::net
