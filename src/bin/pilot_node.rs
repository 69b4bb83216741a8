//! `pilot_node`: see docs/pilot_node.md.
fn main() {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    std::process::exit(biopilot::pilot_node::app::run(&argv));
}
