// placeholder so the target has a source; delete once db/src has real sources.
namespace rigtwin::db {}
