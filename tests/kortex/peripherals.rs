//! Kinova's examples beyond motion, replayed from the protocol's facts: protection zones
//! (100/02), the interconnect's configuration (103–105, 109: accepted and read back; what
//! needs a peripheral fails as with none attached) and the gripper's low-level loop (107).

use super::examples::{
    connect, error_of, move_to_home_stepped, run_for, run_until_end, serve, serve_stepped,
};
use amps_lab::kortex::client::KortexClient;
use amps_lab::kortex::messages::*;
use amps_lab::kortex::realtime::RealTimeClient;
use amps_lab::kortex::server::{Gen3Server, ServerConfig};
use amps_lab::kortex::uid;
use std::time::{Duration, Instant};

const DEADLINE: Duration = Duration::from_secs(20);

/// The example's zone: a 5 × 30 × 40 cm box centred at (0.75, 0, 0.4).
fn example_zone() -> ProtectionZone {
    let row = |c1, c2, c3| {
        Some(RotationMatrixRow {
            column1: c1,
            column2: c2,
            column3: c3,
        })
    };
    ProtectionZone {
        name: "Example Protection Zone".into(),
        is_enabled: true,
        shape: Some(ZoneShape {
            shape_type: ShapeType::RectangularPrism as i32,
            origin: Some(Point {
                x: 0.75,
                y: 0.0,
                z: 0.4,
            }),
            orientation: Some(RotationMatrix {
                row1: row(1.0, 0.0, 0.0),
                row2: row(0.0, 1.0, 0.0),
                row3: row(0.0, 0.0, 1.0),
            }),
            dimensions: vec![0.05, 0.3, 0.4],
            envelope_thickness: 0.0,
        }),
        ..ProtectionZone::default()
    }
}

fn zones(base: &KortexClient) -> Vec<ProtectionZone> {
    base.call::<_, ProtectionZoneList>(uid::READ_ALL_PROTECTION_ZONES, &Empty {})
        .unwrap()
        .protection_zones
}

/// `move_in_front_of_protection_zone`, then `move_to_protection_zone`'s twist of 5 cm/s
/// along +x until the arm stops (the example stops it after 4 s); the tool's x at the end.
fn approach(server: &Gen3Server, base: &KortexClient, stop_beyond: f32) -> f32 {
    let actions = base.subscribe_actions().unwrap();
    let front = crate::reach_pose(
        "Example Cartesian action movement",
        Pose {
            x: 0.65,
            y: 0.0,
            z: 0.4,
            theta_x: 90.0,
            theta_y: 0.0,
            theta_z: 90.0,
        },
    );
    base.execute_action(&front).unwrap();
    run_until_end(server, &actions, 20.0);
    base.unsubscribe(actions).unwrap();
    let twist = TwistCommand {
        reference_frame: CartesianReferenceFrame::Base as i32,
        twist: Some(Twist {
            linear_x: 0.05,
            ..Twist::default()
        }),
        duration: 0,
    };
    base.call::<_, Empty>(uid::SEND_TWIST_COMMAND, &twist)
        .unwrap();
    // In steps of 10 simulated ms, for at most the example's 4 s.
    for _ in 0..400 {
        run_for(server, 0.01);
        let x = base.get_measured_cartesian_pose().unwrap().x;
        if x > stop_beyond || !server.is_moving() {
            base.stop().unwrap();
            return x;
        }
    }
    panic!("the twist neither ended nor passed {stop_beyond} in 4 s");
}

#[test]
fn overview_02_a_protection_zone_stops_the_twist_at_its_face() {
    let server = serve_stepped();
    let base = connect(&server);
    move_to_home_stepped(&server, &base);
    assert!(zones(&base).is_empty());
    // Without the zone the tool passes x = 0.80 (the example's 4 s take it to 0.85).
    assert!(approach(&server, &base, 0.80) > 0.80);
    move_to_home_stepped(&server, &base);
    let handle: ProtectionZoneHandle = base
        .call(uid::CREATE_PROTECTION_ZONE, &example_zone())
        .unwrap();
    let listed = zones(&base);
    assert_eq!(listed.len(), 1);
    assert_eq!(listed[0].name, "Example Protection Zone");
    assert_eq!(listed[0].handle, Some(handle));
    assert_eq!(
        listed[0].shape.as_ref().unwrap().dimensions,
        vec![0.05, 0.3, 0.4]
    );
    // With it the tool stops at the zone's near face, x = 0.725.
    let stopped = approach(&server, &base, 0.80);
    assert!(
        (0.70..=0.725).contains(&stopped),
        "stopped at x = {stopped}"
    );
    move_to_home_stepped(&server, &base);
    base.call::<_, Empty>(uid::DELETE_PROTECTION_ZONE, &handle)
        .unwrap();
    assert!(zones(&base).is_empty());
    let again = base
        .call::<_, Empty>(uid::DELETE_PROTECTION_ZONE, &handle)
        .unwrap_err();
    assert_eq!(error_of(again).1, SubErrorCode::EntityNotFound as u32);
    // A zone without a shape is refused.
    let shapeless = ProtectionZone {
        shape: None,
        ..example_zone()
    };
    let e = base
        .call::<_, ProtectionZoneHandle>(uid::CREATE_PROTECTION_ZONE, &shapeless)
        .unwrap_err();
    assert_eq!(error_of(e).1, SubErrorCode::InvalidParam as u32);
}

/// `InterconnectConfig.EthernetConfiguration` (field numbers of InterconnectConfig.proto).
#[derive(Clone, Copy, PartialEq, Eq, prost::Message)]
struct EthernetConfiguration {
    #[prost(int32, tag = "1")]
    device: i32,
    #[prost(bool, tag = "2")]
    enabled: bool,
    #[prost(int32, tag = "3")]
    speed: i32,
    #[prost(int32, tag = "4")]
    duplex: i32,
}

/// `GPIOState`: identifier (GPIO_IDENTIFIER_INTERCONNECT_PIN1 … = 1 …) and value (1 high).
#[derive(Clone, Copy, PartialEq, Eq, prost::Message)]
struct GpioState {
    #[prost(int32, tag = "1")]
    identifier: i32,
    #[prost(int32, tag = "2")]
    value: i32,
}

/// `GPIOConfiguration`: identifier, mode, pull.
#[derive(Clone, Copy, PartialEq, Eq, prost::Message)]
struct GpioConfig {
    #[prost(int32, tag = "1")]
    identifier: i32,
    #[prost(int32, tag = "2")]
    mode: i32,
    #[prost(int32, tag = "3")]
    pull: i32,
}

/// `I2CWriteParameter`: device (1 expansion), address, timeout, data.
#[derive(Clone, PartialEq, Eq, prost::Message)]
struct I2cWrite {
    #[prost(int32, tag = "1")]
    device: i32,
    #[prost(fixed32, tag = "2")]
    device_address: u32,
    #[prost(fixed32, tag = "5")]
    timeout: u32,
}

const GET_ETHERNET: u32 = 0xe_0003;
const SET_ETHERNET: u32 = 0xe_0004;
const SET_GPIO_CONFIGURATION: u32 = 0xe_0006;
const GET_GPIO_STATE: u32 = 0xe_0007;
const SET_GPIO_STATE: u32 = 0xe_0008;
const I2C_WRITE: u32 = 0xe_000d;

/// The examples find the interconnect in the device list.
fn interconnect_id(base: &KortexClient) -> u8 {
    let devices: DeviceHandles = base.call(uid::READ_ALL_DEVICES, &Empty {}).unwrap();
    let d = devices
        .device_handle
        .iter()
        .find(|d| d.device_type() == DeviceType::Interconnect)
        .expect("an interconnect");
    u8::try_from(d.device_identifier).unwrap()
}

#[test]
fn bridges_103_to_105_and_109_configure_the_interconnect_and_fail_without_a_peripheral() {
    let server = serve();
    let base = connect(&server);
    let id = interconnect_id(&base);
    // 109: the expansion port's Ethernet, enabled at 100 Mb/s full duplex, then read back.
    let ethernet = EthernetConfiguration {
        device: 1,
        enabled: true,
        speed: 2,
        duplex: 2,
    };
    base.call_on::<_, Empty>(id, SET_ETHERNET, &ethernet)
        .unwrap();
    let read: EthernetConfiguration = base
        .call_on(
            id,
            GET_ETHERNET,
            &EthernetConfiguration {
                device: 1,
                ..EthernetConfiguration::default()
            },
        )
        .unwrap();
    assert_eq!(read, ethernet);
    // 104: a pin driven high reads high.
    let high = GpioState {
        identifier: 2,
        value: 1,
    };
    base.call_on::<_, Empty>(id, SET_GPIO_STATE, &high).unwrap();
    let state: GpioState = base
        .call_on(
            id,
            GET_GPIO_STATE,
            &GpioState {
                identifier: 2,
                value: 0,
            },
        )
        .unwrap();
    assert_eq!(state, high);
    // An input with a pull-up and nothing attached reads high (GPIOConfiguration: pin 3,
    // GPIO_MODE_INPUT_FLOATING, GPIO_PULL_UP).
    let input = GpioState {
        identifier: 3,
        value: 0,
    };
    let pull_up = GpioConfig {
        identifier: 3,
        mode: 1,
        pull: 2,
    };
    base.call_on::<_, Empty>(id, SET_GPIO_CONFIGURATION, &pull_up)
        .unwrap();
    let read: GpioState = base.call_on(id, GET_GPIO_STATE, &input).unwrap();
    assert_eq!(read.value, 2, "GPIO_VALUE_HIGH");
    // 105: nothing on the I2C bus answers.
    let write = I2cWrite {
        device: 1,
        device_address: 0x40,
        timeout: 100,
    };
    let e = base.call_on::<_, Empty>(id, I2C_WRITE, &write).unwrap_err();
    assert_eq!(error_of(e).1, SubErrorCode::DeviceDisconnected as u32);
    // Routed elsewhere than the interconnect, the calls are refused.
    let e = base
        .call_on::<_, Empty>(1, SET_ETHERNET, &ethernet)
        .unwrap_err();
    assert_eq!(error_of(e).1, SubErrorCode::InvalidDevice as u32);
}

/// `Common.UARTConfiguration` (Common.proto): port (UART_PORT_EXPANSION = 1), enabled, then
/// the line's enums (UART_SPEED_115200 = 6, UART_WORD_LENGTH_8 = 2, UART_STOP_BITS_1 = 2,
/// UART_PARITY_NONE = 1).
#[derive(Clone, Copy, PartialEq, Eq, prost::Message)]
struct UartConfiguration {
    #[prost(uint32, tag = "1")]
    port_id: u32,
    #[prost(bool, tag = "2")]
    enabled: bool,
    #[prost(int32, tag = "3")]
    speed: i32,
    #[prost(int32, tag = "4")]
    word_length: i32,
    #[prost(int32, tag = "5")]
    stop_bits: i32,
    #[prost(int32, tag = "6")]
    parity: i32,
}

/// `Base.BridgeIdentifier`.
#[derive(Clone, Copy, PartialEq, Eq, prost::Message)]
struct BridgeId {
    #[prost(uint32, tag = "1")]
    bridge_id: u32,
}

/// `Base.BridgePortConfig`: the device's port, then the base's.
#[derive(Clone, Copy, PartialEq, Eq, prost::Message)]
struct BridgePorts {
    #[prost(uint32, tag = "1")]
    target_port: u32,
    #[prost(uint32, tag = "2")]
    out_port: u32,
}

/// `Base.BridgeConfig`: device, type (BRIDGE_TYPE_UART = 1), ports, identifier.
#[derive(Clone, Copy, PartialEq, Eq, prost::Message)]
struct BridgeSetup {
    #[prost(uint32, tag = "1")]
    device_identifier: u32,
    #[prost(int32, tag = "2")]
    bridgetype: i32,
    #[prost(message, optional, tag = "3")]
    port_config: Option<BridgePorts>,
    #[prost(message, optional, tag = "4")]
    bridge_id: Option<BridgeId>,
}

/// `Base.BridgeResult`: identifier and `BridgeStatus`.
#[derive(Clone, Copy, PartialEq, Eq, prost::Message)]
struct BridgeOutcome {
    #[prost(message, optional, tag = "1")]
    bridge_id: Option<BridgeId>,
    #[prost(int32, tag = "2")]
    status: i32,
}

/// `Base.BridgeList`.
#[derive(Clone, PartialEq, Eq, prost::Message)]
struct Bridges {
    #[prost(message, repeated, tag = "1")]
    bridge_config: Vec<BridgeSetup>,
}

const SET_UART: u32 = 0xe_0002;
const ENABLE_BRIDGE: u32 = 0x2_00c1;
const DISABLE_BRIDGE: u32 = 0x2_00c2;
const GET_BRIDGE_LIST: u32 = 0x2_00c3;
const GET_BRIDGE_CONFIG: u32 = 0x2_00c4;
/// `Base.BridgeStatus`.
const BRIDGE_STATUS_OK: i32 = 0;
const BRIDGE_STATUS_UNKNOWN_DEVID: i32 = 2;
const BRIDGE_STATUS_NOT_FOUND: i32 = 4;

/// Example 103: the expansion UART configured, a UART bridge enabled, the example's string
/// written to the base's forwarded port, nothing read back (nothing is wired to the UART),
/// the bridge disabled and the UART turned off.
#[test]
fn uart_bridge_103_forwards_a_port_that_nothing_answers_on() {
    use std::io::{ErrorKind, Read, Write};
    let server = serve();
    let base = connect(&server);
    let id = interconnect_id(&base);
    let uart = |enabled| UartConfiguration {
        port_id: 1,
        enabled,
        speed: 6,
        word_length: 2,
        stop_bits: 2,
        parity: 1,
    };
    base.call_on::<_, Empty>(id, SET_UART, &uart(true)).unwrap();
    let enabled: BridgeOutcome = base
        .call(
            ENABLE_BRIDGE,
            &BridgeSetup {
                device_identifier: u32::from(id),
                bridgetype: 1,
                port_config: None,
                bridge_id: None,
            },
        )
        .unwrap();
    assert_eq!(enabled.status, BRIDGE_STATUS_OK);
    let bridge = enabled.bridge_id.expect("the new bridge's identifier");
    let config: BridgeSetup = base.call(GET_BRIDGE_CONFIG, &bridge).unwrap();
    assert_eq!(config.device_identifier, u32::from(id));
    assert_eq!(config.bridgetype, 1);
    assert_eq!(config.bridge_id, Some(bridge));
    let out_port = u16::try_from(config.port_config.unwrap().out_port).unwrap();
    assert_ne!(out_port, 0);
    let listed: Bridges = base.call(GET_BRIDGE_LIST, &Empty {}).unwrap();
    assert_eq!(listed.bridge_config, vec![config]);

    let address = (server.local_addr().ip(), out_port);
    let mut socket = std::net::TcpStream::connect(address).unwrap();
    socket
        .write_all(b"This data is being written on Interconnect's expansion port UART\n")
        .unwrap();
    socket
        .set_read_timeout(Some(Duration::from_millis(300)))
        .unwrap();
    let mut byte = [0u8; 1];
    let nothing = socket.read(&mut byte).unwrap_err();
    assert!(
        matches!(nothing.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut),
        "the unwired UART sent something back: {nothing}"
    );

    let disabled: BridgeOutcome = base.call(DISABLE_BRIDGE, &bridge).unwrap();
    assert_eq!(disabled.status, BRIDGE_STATUS_OK);
    // The forwarded port closes: the open connection ends and new ones are refused.
    socket.set_read_timeout(Some(DEADLINE)).unwrap();
    assert_eq!(socket.read(&mut byte).unwrap(), 0, "the bridge's end");
    let deadline = Instant::now() + DEADLINE;
    while std::net::TcpStream::connect(address).is_ok() {
        assert!(Instant::now() < deadline, "the bridge's port is still open");
        std::thread::sleep(Duration::from_millis(10));
    }
    let again: BridgeOutcome = base.call(DISABLE_BRIDGE, &bridge).unwrap();
    assert_eq!(again.status, BRIDGE_STATUS_NOT_FOUND);
    let listed: Bridges = base.call(GET_BRIDGE_LIST, &Empty {}).unwrap();
    assert!(listed.bridge_config.is_empty());
    base.call_on::<_, Empty>(id, SET_UART, &uart(false))
        .unwrap();

    // Only the interconnect has a port to bridge to: an actuator is an unknown device here.
    let refused: BridgeOutcome = base
        .call(
            ENABLE_BRIDGE,
            &BridgeSetup {
                device_identifier: 1,
                bridgetype: 1,
                port_config: None,
                bridge_id: None,
            },
        )
        .unwrap();
    assert_eq!(refused.status, BRIDGE_STATUS_UNKNOWN_DEVID);
}

#[test]
fn gripper_low_level_107_reaches_each_target_by_a_proportional_loop() {
    let server = Gen3Server::bind(
        "127.0.0.1:0",
        ServerConfig {
            udp: Some("127.0.0.1:0".parse().unwrap()),
            ..ServerConfig::default()
        },
    )
    .unwrap();
    let base = connect(&server);
    let mut rt =
        RealTimeClient::connect(server.udp_addr().unwrap(), Duration::from_secs(2)).unwrap();
    rt.create_session(
        &amps_lab::kortex::client::Credentials::new("admin", "admin"),
        Duration::from_secs(10),
        Duration::from_secs(2),
    )
    .unwrap();
    let feedback = rt.refresh_feedback().unwrap();
    let motor = |f: &Feedback| {
        f.interconnect
            .as_ref()
            .unwrap()
            .gripper_feedback
            .as_ref()
            .unwrap()
            .motor[0]
    };
    let mut command = Command {
        interconnect: Some(InterconnectCommand {
            command_id: Some(MessageId::default()),
            flags: 0,
            gripper_command: Some(GripperCyclicCommand {
                command_id: Some(MessageId::default()),
                flags: 0,
                motor_cmd: vec![MotorCommand {
                    position: motor(&feedback).position,
                    velocity: 0.0,
                    force: 100.0,
                    ..MotorCommand::default()
                }],
            }),
        }),
        ..Command::holding(&feedback)
    };
    let previous: ServoingModeInformation = base.call(uid::GET_SERVOING_MODE, &Empty {}).unwrap();
    base.set_servoing_mode(ServoingMode::LowLevelServoing)
        .unwrap();
    // The example's keys 4, 9 and 0: 50 %, 100 %, 10 %.
    for target in [50.0f32, 100.0, 10.0] {
        let deadline = Instant::now() + DEADLINE;
        loop {
            let f = rt.refresh(&command).unwrap();
            let error = target - motor(&f).position;
            let cmd = &mut command
                .interconnect
                .as_mut()
                .unwrap()
                .gripper_command
                .as_mut()
                .unwrap()
                .motor_cmd[0];
            if error.abs() < 1.5 {
                cmd.velocity = 0.0;
                rt.refresh(&command).unwrap();
                break;
            }
            cmd.velocity = (2.0 * error.abs()).min(100.0);
            cmd.position = target;
            assert!(
                Instant::now() < deadline,
                "the gripper did not reach {target} %"
            );
        }
        let m = motor(&rt.refresh(&command).unwrap());
        assert!((m.position - target).abs() < 2.0, "{m:?} for {target} %");
    }
    base.call::<_, Empty>(uid::SET_SERVOING_MODE, &previous)
        .unwrap();
    server.shutdown();
}
