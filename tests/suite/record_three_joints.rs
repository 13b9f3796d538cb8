//! The RRP arm on the cylinder path (n = 3: two normal coordinates, a prismatic joint, no Ũ'
//! interval) records like the planar case: both files readable, three joints everywhere, two
//! normal coordinates in the internals, and no acceleration-space picture (it needs n = 2).

use crate::record_support;

use record_support::{read_mcap, read_rrd, record, scenario};

#[test]
fn a_three_joint_arm_records_both_files() {
    let r = record(&scenario("rrp_cylinder", &[]), |_| {});
    let mcap = read_mcap(&r.mcap);
    assert!(mcap.has_summary);
    let m = mcap.on("/arai-tachi/joint_states");
    assert_eq!(
        m[0].json["name"],
        serde_json::json!(["joint1", "joint2", "joint3"])
    );
    let internals = mcap.on("/arai-tachi/internals");
    assert_eq!(internals.len(), r.steps[0].1.len());
    assert_eq!(internals[10].json["xdd_c"].as_array().unwrap().len(), 2);
    assert!(
        internals[10].json["u_prime"][0].is_null(),
        "no interval Ũ' for n = 3"
    );
    let tf = mcap.on("/arai-tachi/transforms");
    assert_eq!(tf[0].json["transforms"].as_array().unwrap().len(), 5);
    for msg in &mcap.messages {
        let schema = &mcap.channels[&msg.topic].2;
        record_support::validate(schema, &msg.json, &msg.topic).unwrap();
    }

    let rrd = read_rrd(&r.rrd);
    assert!(rrd.blueprint_activated);
    assert!(rrd
        .entities
        .contains_key("torque/arai-tachi/saturated/joint3"));
    assert!(rrd.entities.contains_key("xdd/arai-tachi/xdd_c"));
    assert!(!rrd.entities.contains_key("accel/arai-tachi/u_prime"));
    let applied = &rrd.scalars["torque/arai-tachi/applied"];
    assert_eq!(applied.len(), 3 * r.steps[0].1.len());
}
