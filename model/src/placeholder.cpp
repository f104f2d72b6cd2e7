// placeholder so the target has a source; delete once model/src has real sources.
namespace rigtwin::model {}
