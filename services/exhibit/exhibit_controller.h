#pragma once
// The exhibit controller's logic (thesis 7.3.2, "Integrating hands-on
// exhibits"): staff switches decide which exhibits are in the game, and the
// game puts a hands-on exhibit into its special ("free") mode through an
// output line. The logic works on the shared game state through
// GameStatePort; marq-exhibitd wires it to GPIO and to a state store.
//
// The document it keeps (thesis-style XML, addressed by XPath):
//
//   <Game>
//     <Exhibits>
//       <Exhibit id="morse" name="Morse station" mode="normal" modeBy="..."/>
//     </Exhibits>
//     <Hotspots>
//       <Hotspot id="morse" state="free" stateBy="..." output="inactive"/>
//     </Hotspots>
//   </Game>
//
// Switched off, an exhibit's <Exhibit> element is removed (it disappears
// from the game) and its hotspot's state becomes "closed"; switched on, the
// element comes back in mode "normal" and the hotspot is "free". The game
// commands a mode by changing Exhibit/@mode; the mode output is active
// while the exhibit is in the game and its mode is one of its active modes.
// Every change records who or what made it (modeBy, stateBy) and is logged.
//
// Thread safety: none.

#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "marq/net/batch.h"
#include "marq/net/operation.h"

namespace marq::exhibit {

/// The exhibit's view of the shared game state: today a local, persisted
/// net::StateStore (LocalGameState); the DDS client (net::StateClient) is
/// the same two calls over the network.
class GameStatePort {
public:
    virtual ~GameStatePort() = default;
    /// All-or-nothing, durable when it returns.
    virtual net::BatchResult change(std::span<const net::Operation> ops) = 0;
    virtual net::Result query(const net::Operation& op) = 0;
};

struct ExhibitSpec {
    std::string id;          ///< the key in the game state
    std::string name;        ///< for people
    std::string switchLine;  ///< board input: on = in the game
    std::string modeLine;    ///< board output: active = special mode
    std::vector<std::string> activeModes{"free"};
};

/// A mode output that must change, and why.
struct OutputCommand {
    std::string exhibit;
    std::string line;
    bool active = false;
    std::string cause;
};

class ExhibitController {
public:
    ExhibitController(std::vector<ExhibitSpec> exhibits, GameStatePort& state);

    /// Makes the document's skeleton if missing and reconciles it with the
    /// switch positions read at start (by exhibit id). What the state says
    /// otherwise (modes) is the last known state and stays. Also called when
    /// the state server comes back; `occasion` says why a switch position
    /// differs from the state, for the log and stateBy.
    void start(const std::map<std::string, bool>& switchOn,
               const std::string& occasion = "changed while marq-exhibitd was not running");
    /// A debounced switch change; `cause` names the switch and its edges.
    void switchChanged(const std::string& exhibitId, bool on, const std::string& cause);
    /// A game-state command: sets the exhibit's mode. NoMatch if the exhibit
    /// is switched off (it is not in the game), InvalidArgument for an
    /// unknown exhibit.
    net::Result command(const std::string& exhibitId, const std::string& mode,
                        const std::string& cause);

    /// The outputs whose level differs from what was last handed out (all
    /// of them on the first call), from the current state.
    std::vector<OutputCommand> pendingOutputs();
    /// Records levels just driven in the state, on the exhibit's hotspot
    /// (`output="active"` or `"inactive"`), so the staff console shows what
    /// the output does, not only what the mode implies. A failure is
    /// logged, not thrown: the output has moved whatever the record says.
    void recordOutputs(const std::vector<OutputCommand>& driven);

    bool inGame(const std::string& exhibitId);
    /// "" when the exhibit is not in the game.
    std::string mode(const std::string& exhibitId);
    std::string hotspotState(const std::string& exhibitId);
    /// "morse on (free), enigma off" for the service status line.
    std::string summary();
    const std::vector<ExhibitSpec>& exhibits() const { return exhibits_; }

private:
    const ExhibitSpec* find(const std::string& id) const;
    std::optional<std::string> attribute(const std::string& xpath);
    void apply(const std::vector<net::Operation>& ops, const std::string& what);
    std::vector<net::Operation> switchOps(const ExhibitSpec& e, bool on, const std::string& cause);

    std::vector<ExhibitSpec> exhibits_;
    GameStatePort& state_;
    std::map<std::string, bool> applied_;  // exhibit id -> last output level handed out
};

/// XPath of an exhibit's element and of its hotspot.
std::string exhibitXPath(const std::string& id);
std::string hotspotXPath(const std::string& id);

}  // namespace marq::exhibit
