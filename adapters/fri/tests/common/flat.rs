//! Flattens decoded messages into the `path value` lines that
//! `reference/golden.py` writes, so Rust and Python results compare field
//! by field.

use ergo_fri::proto;

/// `path value` lines.
#[derive(Debug, Default)]
pub(crate) struct Flat(pub(crate) Vec<String>);

impl Flat {
    fn num(&mut self, path: &str, v: impl ToString) {
        self.0.push(format!("{path} {}", v.to_string()));
    }

    fn f(&mut self, path: &str, v: f64) {
        self.0.push(format!("{path} {v:?}"));
    }

    fn doubles(&mut self, path: &str, v: &[f64]) {
        for (i, x) in v.iter().enumerate() {
            self.f(&format!("{path}[{i}]"), *x);
        }
    }

    fn joints(&mut self, path: &str, v: Option<&proto::JointValues>) {
        if let Some(v) = v {
            self.doubles(&format!("{path}.value"), &v.value);
        }
    }

    fn header(&mut self, h: &proto::MessageHeader) {
        self.num("header.messageIdentifier", h.messageIdentifier);
        self.num("header.sequenceCounter", h.sequenceCounter);
        self.num(
            "header.reflectedSequenceCounter",
            h.reflectedSequenceCounter,
        );
    }

    fn timestamp(&mut self, path: &str, t: Option<&proto::TimeStamp>) {
        if let Some(t) = t {
            self.num(&format!("{path}.sec"), t.sec);
            self.num(&format!("{path}.nanosec"), t.nanosec);
        }
    }

    fn transformation(&mut self, path: &str, t: Option<&proto::Transformation>) {
        if let Some(t) = t {
            self.0.push(format!("{path}.name {}", t.name.as_str()));
            self.doubles(&format!("{path}.element"), &t.element);
            self.timestamp(&format!("{path}.timestamp"), t.timestamp());
        }
    }

    fn io(&mut self, path: &str, v: &[proto::FriIOValue]) {
        for (i, io) in v.iter().enumerate() {
            let p = format!("{path}[{i}]");
            self.0.push(format!("{p}.name {}", io.name.as_str()));
            self.num(&format!("{p}.type"), io.r#type.0);
            self.num(&format!("{p}.direction"), io.direction.0);
            if let Some(d) = io.digitalValue() {
                self.num(&format!("{p}.digitalValue"), d);
            }
            if let Some(a) = io.analogValue() {
                self.f(&format!("{p}.analogValue"), *a);
            }
        }
    }

    fn redundancy(&mut self, path: &str, r: Option<&proto::RedundancyInformation>) {
        if let Some(r) = r {
            self.num(&format!("{path}.strategy"), r.strategy.0);
            self.f(&format!("{path}.value"), r.value);
        }
    }

    fn end_of(&mut self, e: Option<&proto::MessageEndOf>) {
        if let Some(e) = e {
            if let Some(n) = e.messageLength() {
                self.num("endOfMessageData.messageLength", n);
            }
            if let Some(c) = e.messageChecksum().and_then(|c| c.crc32()) {
                self.num("endOfMessageData.messageChecksum.crc32", c);
            }
        }
    }

    /// Lines of a monitoring message.
    pub(crate) fn monitoring(m: &proto::FRIMonitoringMessage) -> Vec<String> {
        let mut f = Flat::default();
        f.header(&m.header);
        if let Some(r) = m.robotInfo() {
            if let Some(n) = r.numberOfJoints() {
                f.num("robotInfo.numberOfJoints", n);
            }
            if let Some(s) = r.safetyState() {
                f.num("robotInfo.safetyState", s.0);
            }
            for (i, d) in r.driveState.iter().enumerate() {
                f.num(&format!("robotInfo.driveState[{i}]"), d.0);
            }
            if let Some(o) = r.operationMode() {
                f.num("robotInfo.operationMode", o.0);
            }
            if let Some(c) = r.controlMode() {
                f.num("robotInfo.controlMode", c.0);
            }
        }
        if let Some(d) = m.monitorData() {
            f.joints(
                "monitorData.measuredJointPosition",
                d.measuredJointPosition(),
            );
            f.joints("monitorData.measuredTorque", d.measuredTorque());
            f.joints(
                "monitorData.commandedJointPosition",
                d.commandedJointPosition(),
            );
            f.joints("monitorData.commandedTorque", d.commandedTorque());
            f.joints("monitorData.externalTorque", d.externalTorque());
            if let Some(e) = d.externalForce() {
                f.doubles("monitorData.externalForce.element", &e.element);
            }
            f.io("monitorData.readIORequest", &d.readIORequest);
            f.transformation(
                "monitorData.measuredCartesianPose",
                d.measuredCartesianPose(),
            );
            f.redundancy(
                "monitorData.measuredRedundancyInformation",
                d.measuredRedundancyInformation(),
            );
            f.timestamp("monitorData.timestamp", d.timestamp());
        }
        if let Some(c) = m.connectionInfo() {
            f.num("connectionInfo.sessionState", c.sessionState.0);
            f.num("connectionInfo.quality", c.quality.0);
            if let Some(p) = c.sendPeriod() {
                f.num("connectionInfo.sendPeriod", p);
            }
            if let Some(r) = c.receiveMultiplier() {
                f.num("connectionInfo.receiveMultiplier", r);
            }
        }
        if let Some(i) = m.ipoData() {
            f.joints("ipoData.jointPosition", i.jointPosition());
            f.transformation("ipoData.cartesianPose", i.cartesianPose());
            f.redundancy("ipoData.redundancyInformation", i.redundancyInformation());
            if let Some(c) = i.clientCommandMode() {
                f.num("ipoData.clientCommandMode", c.0);
            }
            if let Some(o) = i.overlayType() {
                f.num("ipoData.overlayType", o.0);
            }
            if let Some(t) = i.trackingPerformance() {
                f.f("ipoData.trackingPerformance", *t);
            }
        }
        for (i, t) in m.requestedTransformations.iter().enumerate() {
            f.transformation(&format!("requestedTransformations[{i}]"), Some(t));
        }
        f.end_of(m.endOfMessageData());
        f.0
    }

    /// Lines of a command message.
    pub(crate) fn command(c: &proto::FRICommandMessage) -> Vec<String> {
        let mut f = Flat::default();
        f.header(&c.header);
        if let Some(d) = c.commandData() {
            f.joints("commandData.jointPosition", d.jointPosition());
            if let Some(w) = d.cartesianWrenchFeedForward() {
                f.doubles("commandData.cartesianWrenchFeedForward.element", &w.element);
            }
            f.joints("commandData.jointTorque", d.jointTorque());
            for (i, t) in d.commandedTransformations.iter().enumerate() {
                f.transformation(
                    &format!("commandData.commandedTransformations[{i}]"),
                    Some(t),
                );
            }
            f.io("commandData.writeIORequest", &d.writeIORequest);
            f.transformation("commandData.cartesianPose", d.cartesianPose());
            f.redundancy(
                "commandData.redundancyInformation",
                d.redundancyInformation(),
            );
        }
        f.end_of(c.endOfMessageData());
        f.0
    }
}

/// Compares two sets of lines, values numerically where both parse as f64.
pub(crate) fn assert_same_fields(ours: &[String], reference: &[String], what: &str) {
    let key = |l: &String| {
        let (p, v) = l.split_once(' ').unwrap_or((l, ""));
        let v = v
            .parse::<f64>()
            .map(|x| format!("{:016x}", x.to_bits()))
            .unwrap_or(v.to_owned());
        format!("{p} {v}")
    };
    let mut a: Vec<String> = ours.iter().map(key).collect();
    let mut b: Vec<String> = reference.iter().map(key).collect();
    a.sort();
    b.sort();
    for l in &b {
        assert!(a.contains(l), "{what}: Rust lacks the reference's `{l}`");
    }
    for l in &a {
        assert!(
            b.contains(l),
            "{what}: Rust has `{l}`, the reference does not"
        );
    }
}
