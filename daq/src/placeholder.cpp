// placeholder so the target has a source; delete once daq/src has real sources.
namespace rigtwin::daq {}
