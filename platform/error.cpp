#include "platform/error.h"

namespace th {

const char *errorCodeName(ErrorCode code)
{
	switch (code) {
	case ErrorCode::InvalidArgument:
		return "invalid argument";
	case ErrorCode::NotFound:
		return "not found";
	case ErrorCode::Io:
		return "I/O error";
	case ErrorCode::Corrupt:
		return "corrupt";
	case ErrorCode::Unsupported:
		return "unsupported";
	case ErrorCode::Device:
		return "device error";
	case ErrorCode::Internal:
		return "internal error";
	case ErrorCode::Timeout:
		return "timeout";
	case ErrorCode::Transient:
		return "passing fault";
	case ErrorCode::DeviceLost:
		return "device lost";
	}
	return "unknown error";
}

} // namespace th
