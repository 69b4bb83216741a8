//! `puma_node`: see docs/puma_node.md.
fn main() {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    std::process::exit(biopilot::puma_node::app::run(&argv));
}
