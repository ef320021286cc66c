// Where the grammar and the intent classifier meet: the classifier fills in
// when the grammar found nothing, and a disagreement about something that
// would change the car becomes a question to the driver.
//
// Private to scadas_backend_local.
#pragma once

#include "refiner_rules.hpp"
#include "scadas/backends/local/intent_classifier.hpp"
#include "scadas/core/refiner.hpp"

namespace scadas::grammar {

// The grammar's rule for text t, reconciled with the classifier's guess.
Rule Reconcile(const Text& t, Rule grammar, const IntentGuess& guess, const RefinerContext& ctx);

}  // namespace scadas::grammar
