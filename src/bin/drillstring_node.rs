//! `drillstring_node`: the drillstring simulator as a ROS 2 node.

use drillstring_sim::node::args::{ArgsError, NodeArgs, USAGE};

fn main() {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let args = match NodeArgs::parse(&argv) {
        Ok(a) => a,
        Err(ArgsError::Help) => {
            println!("{USAGE}");
            return;
        }
        Err(e) => {
            eprintln!("error: {e}\n\n{USAGE}");
            std::process::exit(2);
        }
    };
    if let Err(e) = drillstring_sim::node::run(args) {
        let e = anyhow::Error::from(e);
        eprintln!("error: {e:#}");
        std::process::exit(2);
    }
}
