#!/usr/bin/env bash
# Makes an SROS2 keystore with openssl alone, in the layout
# `ros2 security create_keystore` and `create_enclave` write (sros2 is not
# installable here), and adds enclaves to it:
#
#   scripts/make_keystore.sh KEYSTORE ENCLAVE node|peer NAMESPACE
#
# KEYSTORE/public/ca.cert.pem (identity and permissions CA, one CA as sros2
# makes), KEYSTORE/private/ca.key.pem, KEYSTORE/enclaves/governance.p7s and,
# per enclave, KEYSTORE/enclaves/ENCLAVE/{identity_ca.cert.pem, cert.pem,
# key.pem, permissions_ca.cert.pem, governance.p7s, permissions.p7s} (the
# files rmw reads). The identity's subject is CN=ENCLAVE, as sros2 writes.
# The governance is sros2's default: authenticated participants only,
# discovery, liveliness and data encrypted, messages signed.
#
# The permissions name what the drillstring node in NAMESPACE uses:
#   node: publishes its outputs and service replies under NAMESPACE,
#         rosout, /clock, /diagnostics, /parameter_events and
#         ros_discovery_info; subscribes to its inputs and service requests
#         under NAMESPACE, /clock and ros_discovery_info.
#   peer: the mirror image (a client of that node: writes its inputs and
#         requests, reads its outputs and replies, and the shared topics).
set -euo pipefail
if [ $# -ne 4 ] || { [ "$3" != node ] && [ "$3" != peer ]; }; then
  echo "usage: $0 KEYSTORE ENCLAVE node|peer NAMESPACE" >&2
  exit 2
fi
ks="$1" enclave="$2" role="$3" ns="${4%/}"
case "$enclave" in /*) ;; *) echo "ENCLAVE must be absolute (e.g. /rig/sim): $enclave" >&2; exit 2 ;; esac
case "$ns" in /*) ;; *) echo "NAMESPACE must be absolute (e.g. /rig): $ns" >&2; exit 2 ;; esac
mkdir -p "$ks/public" "$ks/private" "$ks/enclaves"
ks="$(cd "$ks" && pwd)"
# A 10-year validity from now, as sros2 gives.
not_before="$(date -u +%Y-%m-%dT%H:%M:%S)"
not_after="$(date -u -d '+10 years' +%Y-%m-%dT%H:%M:%S)"

# The domains both documents cover (sros2's: 0..230), indented by $1.
domains() {
  printf '%s<domains>\n%s  <id_range>\n%s    <min>0</min>\n%s    <max>230</max>\n%s  </id_range>\n%s</domains>\n' \
    "$1" "$1" "$1" "$1" "$1" "$1"
}

if [ ! -f "$ks/private/ca.key.pem" ]; then
  openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 -out "$ks/private/ca.key.pem" 2>/dev/null
  openssl req -x509 -new -key "$ks/private/ca.key.pem" -out "$ks/public/ca.cert.pem" -days 3650 \
    -subj "/CN=sros2testCA" -sha256
  for f in identity_ca permissions_ca; do
    ln -sf ca.cert.pem "$ks/public/$f.cert.pem"
    ln -sf ca.key.pem "$ks/private/$f.key.pem"
  done
  cat >"$ks/enclaves/governance.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
$(domains "      ")
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
  openssl smime -sign -text -in "$ks/enclaves/governance.xml" -out "$ks/enclaves/governance.p7s" \
    -signer "$ks/public/permissions_ca.cert.pem" -inkey "$ks/private/permissions_ca.key.pem"
fi

dir="$ks/enclaves${enclave}"
mkdir -p "$dir"
openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 -out "$dir/key.pem" 2>/dev/null
# openssl's -subj separates attributes by '/': the enclave's are escaped.
openssl req -new -key "$dir/key.pem" -out "$dir/req.pem" -subj "/CN=${enclave//\//\\/}" -sha256
openssl x509 -req -in "$dir/req.pem" -CA "$ks/public/identity_ca.cert.pem" \
  -CAkey "$ks/private/identity_ca.key.pem" -out "$dir/cert.pem" -days 3650 -sha256 \
  -set_serial "0x$(openssl rand -hex 8)" 2>/dev/null
rm -f "$dir/req.pem"
cp "$ks/public/identity_ca.cert.pem" "$dir/identity_ca.cert.pem"
cp "$ks/public/permissions_ca.cert.pem" "$dir/permissions_ca.cert.pem"
cp "$ks/enclaves/governance.p7s" "$dir/governance.p7s"

topics() { for t in "$@"; do printf '            <topic>%s</topic>\n' "$t"; done; }
shared_out=(rt/rosout rt/parameter_events ros_discovery_info)
shared_in=(ros_discovery_info)
if [ "$role" = node ]; then
  publish=("${shared_out[@]}" rt/clock rt/diagnostics "rt$ns/*" "rr$ns/*")
  subscribe=("${shared_in[@]}" rt/clock "rt$ns/*" "rq$ns/*")
else
  publish=("${shared_out[@]}" "rt$ns/*" "rq$ns/*")
  subscribe=("${shared_in[@]}" rt/clock rt/diagnostics rt/rosout rt/parameter_events "rt$ns/*" "rr$ns/*")
fi
cat >"$dir/permissions.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$enclave">
      <subject_name>CN=$enclave</subject_name>
      <validity>
        <not_before>$not_before</not_before>
        <not_after>$not_after</not_after>
      </validity>
      <allow_rule>
$(domains "        ")
        <publish>
          <topics>
$(topics "${publish[@]}")
          </topics>
        </publish>
        <subscribe>
          <topics>
$(topics "${subscribe[@]}")
          </topics>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
openssl smime -sign -text -in "$dir/permissions.xml" -out "$dir/permissions.p7s" \
  -signer "$ks/public/permissions_ca.cert.pem" -inkey "$ks/private/permissions_ca.key.pem"
echo "enclave $enclave ($role of $ns) in $dir"
