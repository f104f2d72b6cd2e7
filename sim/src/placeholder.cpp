// placeholder so the target has a source; delete once sim/src has real sources.
namespace rigtwin::sim {}
